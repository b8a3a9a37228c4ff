#version 460
// svgf_remodulate.comp: the filtered illumination times the G-buffer albedo
// plus the emission of the visible surface, into the image resolve
// tonemaps. The exact inverse of pt.rgen's demodulation.
// With SV_FLAG_SPLIT (--split-lighting) the illumination is the sum of the
// direct (SV_B_IN) and indirect (SV_B_IN2) channels, filtered apart.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "svgf_common.glsl"

layout(set = 0, binding = SV_B_IN, rgba32f) uniform readonly image2D in_img;
layout(set = 0, binding = SV_B_IN2, rgba32f) uniform readonly image2D in2_img;
layout(set = 0, binding = SV_B_ALBEDO, rgba8) uniform readonly image2D albedo;
layout(set = 0, binding = SV_B_EMISSION, r11f_g11f_b10f) uniform readonly image2D emission;
layout(set = 0, binding = SV_B_OUT, rgba32f) uniform writeonly image2D out_img;

void main()
{
	ivec2 pix = ivec2(gl_GlobalInvocationID.xy);
	if (!inside(pix))
		return;
	vec3 c = imageLoad(in_img, pix).rgb;
	if ((pc.q.x & SV_FLAG_SPLIT) != 0u)
		c += imageLoad(in2_img, pix).rgb;
	if ((pc.q.x & SV_FLAG_REMODULATE) != 0u)
		c = max(imageLoad(albedo, pix).rgb, vec3(GB_ALBEDO_MIN)) * c + imageLoad(emission, pix).rgb;
	if (!finite3(c))
		c = vec3(0.0);
	imageStore(out_img, pix, vec4(c, 1.0));
}
