// svgf_moments.glsl: what the moments images hold. The luminance mean's EMA
// and the colour's run with the same weights, taps and lambda; where their
// alphas are equal too and the colour history stays unfiltered (svgf.c,
// svgf_mean_from_colour), the EMA being linear, the mean is the luminance of
// the colour history (the same pixel's): the image holds the variance alone
// (r32f, SV_SC_MEAN_LUM). Otherwise it holds (mean, variance) (rg32f). The
// bindings carry no format (shaderStorageImage*WithoutFormat): one shader
// for both.
#ifndef SVGF_MOMENTS_GLSL
#define SVGF_MOMENTS_GLSL

layout(constant_id = SV_SC_MEAN_LUM) const bool sc_mean_lum = false;

// (mean, variance) from a moments texel and its pixel's colour history
vec2 moments_unpack(vec4 stored, vec3 colour)
{
	return sc_mean_lum ? vec2(luminance(colour), stored.x) : stored.xy;
}

vec4 moments_pack(vec2 mean_var)
{
	return sc_mean_lum ? vec4(mean_var.y, 0.0, 0.0, 0.0) : vec4(mean_var, 0.0, 0.0);
}

#endif
