#version 460
// svgf_remodulate.comp: remodulation (svgf_remod.glsl) as a pass, into the
// image resolve tonemaps: after the temporal pass (temporal mode), after
// the variance pass (0 iterations), with split lighting, and where the
// filtered illumination is read back (o.readback, the test hook); else the
// last a-trous iteration remodulates itself (SV_FLAG_FINAL).
// With SV_FLAG_SPLIT (--split-lighting) the illumination is the sum of the
// direct (SV_B_IN) and indirect (SV_B_IN2) channels, filtered apart.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_image_load_formatted : require // the id image: r16ui or r32ui
#include "shared.h"
#include "svgf_common.glsl"
#include "svgf_remod.glsl"

layout(set = 0, binding = SV_B_IN, rgba32f) uniform readonly image2D in_img;
layout(set = 0, binding = SV_B_IN2, rgba32f) uniform readonly image2D in2_img;
layout(set = 0, binding = SV_B_OUT, rgba32f) uniform writeonly image2D out_img;

void main()
{
	ivec2 pix = ivec2(gl_GlobalInvocationID.xy);
	if (!inside(pix))
		return;
	vec3 c = imageLoad(in_img, pix).rgb;
	if ((pc.q.x & SV_FLAG_SPLIT) != 0u)
		c += imageLoad(in2_img, pix).rgb;
	imageStore(out_img, pix, remodulate(pix, c));
}
