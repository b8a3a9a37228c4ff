#version 460
// svgf_atrous.comp: one edge-avoiding a-trous iteration (Schied et al. 2017,
// section 4.3; Dammertz et al. 2010): 5x5 B3-spline taps at pc.q.y pixel
// spacing, weighted by depth, normal and luminance (scaled by the 3x3
// Gaussian-prefiltered standard deviation). Variance is carried with the
// squared weights.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "svgf_common.glsl"

layout(set = 0, binding = SV_B_GB_DM, rgba32f) uniform readonly image2D gb_dm;
layout(set = 0, binding = SV_B_GB_NI, rgba32f) uniform readonly image2D gb_ni;
layout(set = 0, binding = SV_B_IN, rgba32f) uniform readonly image2D in_img;
layout(set = 0, binding = SV_B_OUT, rgba32f) uniform writeonly image2D out_img;
layout(set = 0, binding = SV_B_HIST_CUR, rgba32f) uniform writeonly image2D hist_cur;

vec4 load_in(ivec2 q)
{
	vec4 v = imageLoad(in_img, q);
	return finite4(v) ? vec4(v.rgb, max(v.a, 0.0)) : vec4(0.0);
}

void main()
{
	ivec2 pix = ivec2(gl_GlobalInvocationID.xy);
	if (!inside(pix))
		return;
	vec4 c = load_in(pix);
	vec4 ni = imageLoad(gb_ni, pix);
	vec4 o = c;
	if (ni.w != 0.0) {
		vec4 dm = imageLoad(gb_dm, pix);
		// 3x3 Gaussian (1/4, 1/8, 1/16) of the variance
		float vf = 0.0, vw = 0.0;
		for (int dy = -1; dy <= 1; dy++)
			for (int dx = -1; dx <= 1; dx++) {
				ivec2 q = pix + ivec2(dx, dy);
				if (!inside(q))
					continue;
				float k = (dx == 0 ? 0.5 : 0.25) * (dy == 0 ? 0.5 : 0.25);
				vf += k * load_in(q).a;
				vw += k;
			}
		vf /= vw;
		float phi_l = pc.p.w * sqrt(max(vf, 0.0)) + 1e-10;
		float lc = luminance(c.rgb);
		const float h[3] = float[3](0.375, 0.25, 0.0625);
		int step = int(pc.q.y);
		vec3 sc = vec3(0.0);
		float sv = 0.0, sw = 0.0;
		for (int yy = -2; yy <= 2; yy++)
			for (int xx = -2; xx <= 2; xx++) {
				ivec2 q = pix + ivec2(xx, yy) * step;
				if (!inside(q))
					continue;
				vec4 cq = load_in(q);
				float wh = h[abs(xx)] * h[abs(yy)];
				float w = wh;
				if (xx != 0 || yy != 0) {
					vec4 nq = imageLoad(gb_ni, q);
					float zq = imageLoad(gb_dm, q).x;
					float dist = float(step) * length(vec2(xx, yy));
					float wz = abs(dm.x - zq) / depth_sigma(dm.x, dm.y, dist);
					float wl = abs(lc - luminance(cq.rgb)) / phi_l;
					float wn = normal_weight(ni.xyz, nq.xyz);
					w = wh * wn * exp(-wz - wl);
				}
				sc += w * cq.rgb;
				sv += w * w * cq.a;
				sw += w;
			}
		// sw >= the centre's 0.375^2: no division by zero
		o = vec4(sc / sw, sv / (sw * sw));
		if (!finite4(o))
			o = c;
	}
	imageStore(out_img, pix, o);
	if ((pc.q.x & SV_FLAG_WRITE_HIST) != 0u)
		imageStore(hist_cur, pix, vec4(o.rgb, 0.0));
}
