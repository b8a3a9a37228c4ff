// gbuffer_pack.glsl: the G-buffer's encodings, shared by its writers (the
// raster pass, the traced G-buffer) and its readers (the SVGF passes).
// src/pack.c is the same on the host (dump, tests).
//   normal: octahedral (Cigolle et al. 2014, "A Survey of Efficient
//           Representations for Independent Unit Vectors"), two 16-bit
//           snorm channels; worst angle error 6.5e-5 rad (tests/unit/test_pack.c)
//   id:     (instance + 1) * 2 + 1 where the surface is seen from its back,
//           0 = sky, in a 16-bit (or 32-bit) uint image; the albedo and
//           emission come from the instance's material (gb_albedo_of,
//           gb_emission_of), so demodulation and remodulation compute the
//           same fp32 values from the same id
//   grad:   the depth's screen gradient, a half float, so clamped into
//           half's range; the motion is derived where it is read
//           (gbuffer_motion.glsl)
#ifndef GBUFFER_PACK_GLSL
#define GBUFFER_PACK_GLSL

float sign_not_zero(float v)
{
	return v >= 0.0 ? 1.0 : -1.0;
}

vec2 oct_encode(vec3 n)
{
	vec3 p = n / (abs(n.x) + abs(n.y) + abs(n.z));
	return p.z >= 0.0 ? p.xy : (1.0 - abs(p.yx)) * vec2(sign_not_zero(p.x), sign_not_zero(p.y));
}

vec3 oct_decode(vec2 e)
{
	vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
	if (n.z < 0.0)
		n.xy = (1.0 - abs(n.yx)) * vec2(sign_not_zero(n.x), sign_not_zero(n.y));
	return normalize(n);
}

uint gb_id_pack(uint inst, bool front)
{
	return ((inst + 1u) << 1) | (front ? 0u : 1u);
}

// the instance of a G-buffer id other than 0 (the sky)
uint gb_id_instance(uint id)
{
	return (id >> 1) - 1u;
}

// what demodulation divides by: the sky's 0 as GB_ALBEDO_MIN too
vec3 gb_albedo_of(MaterialData m, uint id)
{
	return max(id == 0u ? vec3(0.0) : m.albedo.rgb, vec3(GB_ALBEDO_MIN));
}

// what demodulation subtracts: the front side's emission (the path tracer
// collects no other)
vec3 gb_emission_of(MaterialData m, uint id)
{
	return id == 0u || (id & 1u) != 0u ? vec3(0.0) : m.emission.rgb;
}

vec4 grad_pack(float grad)
{
	return vec4(min(grad, 65504.0), 0.0, 0.0, 0.0); // largest finite half
}

#endif
