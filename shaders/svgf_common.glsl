// svgf_common.glsl: what the SVGF compute passes share.
#ifndef SVGF_COMMON_GLSL
#define SVGF_COMMON_GLSL

layout(local_size_x = PT_WORKGROUP_X, local_size_y = PT_WORKGROUP_Y) in;
layout(set = 0, binding = SV_B_FRAME, std140) uniform Frame { FrameUniforms u; };
// p: colour alpha, moments alpha, sigma_z, sigma_l; q: SV_FLAG_*, a-trous step, sigma_n bits
layout(push_constant) uniform Push { SvgfPush pc; }; // shared.h

float luminance(vec3 c)
{
	return dot(c, vec3(0.2126, 0.7152, 0.0722)); // Rec. 709
}

bool finite3(vec3 v)
{
	return !any(isnan(v)) && !any(isinf(v));
}

bool finite4(vec4 v)
{
	return !any(isnan(v)) && !any(isinf(v));
}

bool inside(ivec2 q)
{
	return all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, ivec2(u.size.xy)));
}

layout(constant_id = SV_SC_SIGMA_N_PAPER) const bool sc_sigma_n_paper = true;

// normal edge-stopping weight max(dot, 0)^sigma_n: the paper's 128 = 2^7 is
// seven squarings instead of pow's exp2(128 log2 x)
float normal_weight(vec3 a, vec3 b)
{
	float w = max(dot(a, b), 0.0);
	if (!sc_sigma_n_paper)
		return pow(w, uintBitsToFloat(pc.q.z));
	w *= w;
	w *= w;
	w *= w;
	w *= w;
	w *= w;
	w *= w;
	return w * w;
}

// depth edge-stopping scale: screen gradient times tap distance, plus a
// relative floor so a surface facing the camera (gradient 0) still filters
float depth_sigma(float z, float grad, float dist)
{
	return pc.p.z * grad * dist + 1e-3 * abs(z) + 1e-20;
}

#ifdef ATROUS_RADIUS
// a-trous kernels (svgf_atrous*.glsl): B-spline weights per axis, centre out
#if ATROUS_RADIUS == 2
const float atrous_h[3] = float[3](0.375, 0.25, 0.0625); // the paper's B3 spline
#elif ATROUS_RADIUS == 1
const float atrous_h[2] = float[2](0.5, 0.25); // linear spline (Q2RTX's A-SVGF)
#else
#error "ATROUS_RADIUS: 1 or 2"
#endif
#define ATROUS_H00 (atrous_h[0] * atrous_h[0])
#endif

#endif
