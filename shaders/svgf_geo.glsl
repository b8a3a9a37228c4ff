// svgf_geo.glsl: this frame's geometry for the variance and a-trous passes,
// read from the G-buffer itself (depth r32f, octahedral normal rg16 snorm)
// and decoded per tap: no decoded copy in the memory plan (16 B/px less).
// The temporal pass declares the same bindings itself.
#ifndef SVGF_GEO_GLSL
#define SVGF_GEO_GLSL

#include "gbuffer_pack.glsl"

layout(set = 0, binding = SV_B_GB_DEPTH, r32f) uniform readonly image2D gb_depth;
layout(set = 0, binding = SV_B_GB_NORMAL, rg16_snorm) uniform readonly image2D gb_normal;

// xyz world normal, w linear depth; 0 = sky (the G-buffer's depth 0). Both
// loads unconditional and a select, not a branch: the taps stay straight-line
// code for lavapipe's SIMD lanes.
vec4 load_geo(ivec2 q)
{
	float z = imageLoad(gb_depth, q).x;
	vec3 n = oct_decode(imageLoad(gb_normal, q).xy);
	return z == 0.0 ? vec4(0.0) : vec4(n, z);
}

#endif
