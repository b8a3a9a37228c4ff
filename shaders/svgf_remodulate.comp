#version 460
// svgf_remodulate.comp: the filtered illumination times the albedo plus the
// emission of the visible surface (the G-buffer id's material), into the
// image resolve tonemaps. The exact inverse of pt.rgen's demodulation.
// With SV_FLAG_SPLIT (--split-lighting) the illumination is the sum of the
// direct (SV_B_IN) and indirect (SV_B_IN2) channels, filtered apart.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_image_load_formatted : require // the id image: r16ui or r32ui
#include "shared.h"
#include "svgf_common.glsl"
#include "gbuffer_pack.glsl"

layout(set = 0, binding = SV_B_IN, rgba32f) uniform readonly image2D in_img;
layout(set = 0, binding = SV_B_IN2, rgba32f) uniform readonly image2D in2_img;
layout(set = 0, binding = SV_B_GB_ID) uniform readonly uimage2D gb_id;
layout(set = 0, binding = SV_B_INSTANCES, std430) readonly buffer Instances { InstanceData instances[]; };
layout(set = 0, binding = SV_B_MATERIALS, std430) readonly buffer Materials { MaterialData materials[]; };
layout(set = 0, binding = SV_B_OUT, rgba32f) uniform writeonly image2D out_img;

void main()
{
	ivec2 pix = ivec2(gl_GlobalInvocationID.xy);
	if (!inside(pix))
		return;
	vec3 c = imageLoad(in_img, pix).rgb;
	if ((pc.q.x & SV_FLAG_SPLIT) != 0u)
		c += imageLoad(in2_img, pix).rgb;
	if ((pc.q.x & SV_FLAG_REMODULATE) != 0u) {
		uint id = imageLoad(gb_id, pix).x;
		MaterialData m = materials[id == 0u ? 0u : instances[gb_id_instance(id)].info.x];
		c = gb_albedo_of(m, id) * c + gb_emission_of(m, id);
	}
	if (!finite3(c))
		c = vec3(0.0);
	imageStore(out_img, pix, vec4(c, 1.0));
}
