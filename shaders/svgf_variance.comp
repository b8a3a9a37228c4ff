#version 460
// svgf_variance.comp: where a pixel has under SV_SPATIAL_HISTORY frames of
// history, its colour and luminance variance come from a 7x7 bilateral
// filter (depth, normal) of its neighbours' moments instead (Schied et al.
// 2017, section 4.2). Moments are combined about the centre's mean (shifted
// data), so no m2 - m1^2 of large numbers.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_image_load_formatted : require // the moments: rg32f or r32f
#include "shared.h"
#include "svgf_common.glsl"
#include "svgf_moments.glsl"

#include "svgf_geo.glsl"

layout(set = 0, binding = SV_B_GB_GM, r16f) uniform readonly image2D gb_gm;
layout(set = 0, binding = SV_B_MOM_CUR) uniform readonly image2D mom; // mean, variance (svgf_moments.glsl)
layout(set = 0, binding = SV_B_IN, rgba32f) uniform readonly image2D in_img; // colour, history length
layout(set = 0, binding = SV_B_HIST_CUR, rgba32f) uniform writeonly image2D hist_cur;
layout(set = 0, binding = SV_B_OUT, rgba32f) uniform writeonly image2D out_img;

void main()
{
	ivec2 pix = ivec2(gl_GlobalInvocationID.xy);
	if (!inside(pix))
		return;
	vec4 c = imageLoad(in_img, pix);
	vec4 m = vec4(moments_unpack(imageLoad(mom, pix), c.rgb), c.a, 0.0);
	// the a-trous iteration that writes the colour history keeps this alpha
	if ((pc.q.x & SV_FLAG_WRITE_HIST) != 0u)
		imageStore(hist_cur, pix, vec4(0.0, 0.0, 0.0, m.z));
	vec4 ni = load_geo_gbuffer(pix);
	if (sc_geo_copy)
		imageStore(geo_copy, pix, ni);
	if (m.z >= SV_SPATIAL_HISTORY || ni == vec4(0.0)) {
		if ((pc.q.x & SV_FLAG_VAR_DIRECT) != 0u)
			return; // the first a-trous iteration reads it where it is (svgf_atrous_3x3.comp)
		vec4 o = vec4(c.rgb, max(m.y, 0.0));
		imageStore(out_img, pix, finite4(o) ? o : vec4(0.0));
		return;
	}
	float z = ni.w, grad = imageLoad(gb_gm, pix).x;
	vec3 sc = vec3(0.0);
	float sw = 0.0, s1 = 0.0, s2 = 0.0;
	for (int dy = -3; dy <= 3; dy++)
		for (int dx = -3; dx <= 3; dx++) {
			ivec2 q = pix + ivec2(dx, dy);
			if (!inside(q))
				continue;
			vec4 nq = load_geo_gbuffer(q); // the copy is this pass's own output
			float zq = nq.w;
			vec4 cq = imageLoad(in_img, q);
			vec4 mq = vec4(moments_unpack(imageLoad(mom, q), cq.rgb), 0.0, 0.0);
			if (!finite4(cq) || !finite4(mq))
				continue;
			float dist = length(vec2(dx, dy));
			float wz = exp(-abs(z - zq) / depth_sigma(z, grad, dist));
			float wn = normal_weight(ni.xyz, nq.xyz);
			float w = (dx == 0 && dy == 0) ? 1.0 : wz * wn;
			float d = mq.x - m.x;
			sc += w * cq.rgb;
			s1 += w * d;
			s2 += w * (max(mq.y, 0.0) + d * d);
			sw += w;
		}
	float mean = s1 / sw;
	float var = max(0.0, s2 / sw - mean * mean);
	// short histories: trust the estimate less (the reference implementation's boost)
	var *= SV_SPATIAL_HISTORY / max(m.z, 1.0);
	vec4 o = vec4(sc / sw, var);
	imageStore(out_img, pix, finite4(o) ? o : vec4(0.0));
}
