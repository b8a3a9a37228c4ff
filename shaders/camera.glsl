// camera.glsl: primary rays and the pixel filter, shared by the tracers and
// the raster G-buffer. Needs FrameUniforms as `u`.
// The filter is importance-sampled (Ertl et al.): a sample's ray goes through
// a point drawn from the filter around the pixel centre and every sample
// weighs the same, so a converged pixel is the filter-weighted integral of
// the image plane. Box: uniform over the pixel. Gaussian: sigma 0.5 px cut at
// 1.5 px, radially (r from its inverse CDF, so no rejection).
// Raw mode (FRAME_FLAG_JITTER_SAMPLE) draws each sample's point from its own
// random numbers. Temporal and svgf (FRAME_FLAG_JITTER_FRAME) use one point per
// frame, Halton(2,3) over PF_HALTON_PHASES frames, for every sample and for
// the G-buffer, so demodulation divides by the albedo the rays saw.
#ifndef CAMERA_GLSL
#define CAMERA_GLSL

// radical inverse of i in base b (Halton 1964)
float halton(uint i, uint b)
{
	float f = 1.0, r = 0.0;
	while (i > 0u) {
		f /= float(b);
		r += f * float(i % b);
		i /= b;
	}
	return r;
}

// a point of [0,1)^2 to an offset from the pixel centre, in pixels
vec2 filter_offset(vec2 xi)
{
	if ((u.size.z & FRAME_FLAG_GAUSSIAN) == 0u)
		return xi - 0.5;
	const float s2 = 2.0 * PF_GAUSS_SIGMA * PF_GAUSS_SIGMA;
	float cut = 1.0 - exp(-PF_GAUSS_RADIUS * PF_GAUSS_RADIUS / s2);
	float r = sqrt(-s2 * log(1.0 - xi.x * cut));
	float phi = 6.28318530718 * xi.y;
	return r * vec2(cos(phi), sin(phi));
}

// this frame's offset (temporal/svgf), 0 without FRAME_FLAG_JITTER_FRAME;
// index 1..16: Halton's point 0 is the corner (0, 0)
vec2 frame_jitter()
{
	if ((u.size.z & FRAME_FLAG_JITTER_FRAME) == 0u)
		return vec2(0.0);
	uint i = u.frame.x % PF_HALTON_PHASES + 1u;
	return filter_offset(vec2(halton(i, 2u), halton(i, 3u)));
}

// the world-space direction of the ray through p (pixel coordinates:
// (0, 0) is the top-left corner, pixel centres at + 0.5); unit length up to
// the view matrix's rounding (normalize it for a primary ray)
vec3 camera_ray(vec2 p, vec2 size)
{
	vec2 ndc = p / size * 2.0 - 1.0;
	vec4 target = u.proj_inv * vec4(ndc, 1.0, 1.0);
	return (u.view_inv * vec4(normalize(target.xyz / target.w), 0.0)).xyz;
}

#endif
