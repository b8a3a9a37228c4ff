// svgf_geo.glsl: this frame's geometry for the variance and a-trous passes:
// xyz world normal, w linear depth; 0 = sky (the G-buffer's depth 0).
// load_geo_gbuffer reads the G-buffer itself (depth r32f, octahedral
// normal rg16 snorm) and decodes; with SV_SC_GEO_COPY (CPUs, svgf_geo_copy)
// the variance pass stores that in SV_B_GEO and load_geo reads it back:
// one image load a tap for two and a decode, which on lavapipe is most of
// a 3x3 tap's cost, for 16 B/px that live from the variance pass to the last
// a-trous iteration; elsewhere load_geo decodes per tap (no copy in the plan).
// The temporal pass declares the G-buffer bindings itself.
#ifndef SVGF_GEO_GLSL
#define SVGF_GEO_GLSL

#include "gbuffer_pack.glsl"

layout(set = 0, binding = SV_B_GB_DEPTH, r32f) uniform readonly image2D gb_depth;
layout(set = 0, binding = SV_B_GB_NORMAL, rg16_snorm) uniform readonly image2D gb_normal;
layout(set = 0, binding = SV_B_GEO, rgba32f) uniform image2D geo_copy;
layout(constant_id = SV_SC_GEO_COPY) const bool sc_geo_copy = false;

// Both loads unconditional and a select, not a branch: the taps stay
// straight-line code for lavapipe's SIMD lanes.
vec4 load_geo_gbuffer(ivec2 q)
{
	float z = imageLoad(gb_depth, q).x;
	vec3 n = oct_decode(imageLoad(gb_normal, q).xy);
	return z == 0.0 ? vec4(0.0) : vec4(n, z);
}

// after the variance pass (which writes the copy)
vec4 load_geo(ivec2 q)
{
	return sc_geo_copy ? imageLoad(geo_copy, q) : load_geo_gbuffer(q);
}

#endif
