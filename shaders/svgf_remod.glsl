// svgf_remod.glsl: remodulation, the exact inverse of pt.rgen's
// demodulation: the filtered illumination times the albedo plus the
// emission of the visible surface (the G-buffer id's material).
// svgf_remodulate.comp runs it as a pass; the last a-trous iteration runs
// it itself where nothing reads the filtered illumination (SV_FLAG_FINAL:
// one full-image store and pass less, and on lavapipe a store of rgba32f
// costs four scalar stores a lane). Includers enable
// GL_EXT_shader_image_load_formatted (the id image: r16ui or r32ui).
#ifndef SVGF_REMOD_GLSL
#define SVGF_REMOD_GLSL

#include "gbuffer_pack.glsl"

layout(set = 0, binding = SV_B_GB_ID) uniform readonly uimage2D gb_id;
layout(set = 0, binding = SV_B_INSTANCES, std430) readonly buffer Instances { InstanceData instances[]; };
layout(set = 0, binding = SV_B_MATERIALS, std430) readonly buffer Materials { MaterialData materials[]; };

// SV_FLAG_REMODULATE off (the test hook): c as it is
vec4 remodulate(ivec2 pix, vec3 c)
{
	if ((pc.q.x & SV_FLAG_REMODULATE) != 0u) {
		uint id = imageLoad(gb_id, pix).x;
		MaterialData m = materials[id == 0u ? 0u : instances[gb_id_instance(id)].info.x];
		c = gb_albedo_of(m, id) * c + gb_emission_of(m, id);
	}
	return vec4(finite3(c) ? c : vec3(0.0), 1.0);
}

#endif
