#version 460
// svgf_atrous.comp: one edge-avoiding a-trous iteration (Schied et al. 2017,
// section 4.3; Dammertz et al. 2010): 5x5 B3-spline taps at pc.q.y pixel
// spacing, weighted by depth, normal and luminance (scaled by the 3x3
// Gaussian-prefiltered standard deviation). Variance is carried with the
// squared weights.
//
// Written for lavapipe's SIMD code generator as much as for GPUs: the taps
// are unrolled (constant kernel weights and distances), and every per-tap
// division is a per-pixel reciprocal.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_EXT_shader_image_load_formatted : require // the id image (svgf_remod.glsl): r16ui or r32ui
#include "shared.h"
#include "svgf_common.glsl"
#include "svgf_remod.glsl"

layout(set = 0, binding = SV_B_GB_GM, r16f) uniform readonly image2D gb_gm;
#include "svgf_geo.glsl"

layout(set = 0, binding = SV_B_IN, rgba32f) uniform readonly image2D in_img;
layout(set = 0, binding = SV_B_OUT, rgba32f) uniform writeonly image2D out_img;
layout(set = 0, binding = SV_B_HIST_CUR, rgba32f) uniform image2D hist_cur; // a: the history length (variance pass)

// finite, variance >= 0: the variance pass and every iteration write
// nothing else (no per-tap checks: a third of a tap's arithmetic)
vec4 load_in(ivec2 q)
{
	return imageLoad(in_img, q);
}

void main()
{
	ivec2 pix = ivec2(gl_GlobalInvocationID.xy);
	if (!inside(pix))
		return;
	vec4 c = load_in(pix);
	vec4 ni = load_geo(pix); // xyz normal, w depth; 0: sky
	vec4 o = c;
	if (ni != vec4(0.0)) {
		float grad = imageLoad(gb_gm, pix).x;
		// 3x3 Gaussian (1/4, 1/8, 1/16) of the variance
		float vf = 0.0, vw = 0.0;
		[[unroll]] for (int dy = -1; dy <= 1; dy++)
			[[unroll]] for (int dx = -1; dx <= 1; dx++) {
				ivec2 q = pix + ivec2(dx, dy);
				if (inside(q)) {
					float k = (dx == 0 ? 0.5 : 0.25) * (dy == 0 ? 0.5 : 0.25);
					vf += k * load_in(q).a;
					vw += k;
				}
			}
		// exp(-x) as exp2(-x log2(e)): fold log2(e) into the reciprocals
		const float LOG2E = 1.4426950408889634;
		vf = max(vf / vw, 0.0);
		float inv_l2 = 1.4142135623730951 * LOG2E / pc.p.w; // sqrt(2): the two variances' mean below
		bool centre = (pc.q.x & SV_FLAG_LUM_CENTRE) != 0u;
		float inv_lc = LOG2E / (pc.p.w * sqrt(vf) + 1e-10);
		float lc = luminance(c.rgb);
		int step = int(pc.q.y);
		// depth_sigma(z, grad, step * r) = a r + b for the taps' radii r
		float za = pc.p.z * grad * float(step), zb = 1e-3 * abs(ni.w) + 1e-20;
		const float radius[6] = float[6](0.0, 1.0, 1.4142135623730951, 2.0, 2.23606797749979, 2.8284271247461903);
		float inv_z[6];
		[[unroll]] for (int r = 1; r < 6; r++)
			inv_z[r] = LOG2E / (za * radius[r] + zb);
		const float h[3] = float[3](0.375, 0.25, 0.0625);
		// the centre: weight h0^2 = 0.140625 >= the sum's floor
		vec3 sc = 0.140625 * c.rgb;
		float sv = 0.140625 * 0.140625 * c.a, sw = 0.140625;
		[[unroll]] for (int yy = -2; yy <= 2; yy++)
			[[unroll]] for (int xx = -2; xx <= 2; xx++) {
				if (xx == 0 && yy == 0)
					continue;
				ivec2 q = pix + ivec2(xx, yy) * step;
				if (inside(q)) {
					vec4 cq = load_in(q);
					vec4 nq = load_geo(q);
					int ri = xx * xx + yy * yy; // 1 2 4 5 8 -> radius index 1..5
					int r = ri == 1 ? 1 : ri == 2 ? 2 : ri == 4 ? 3 : ri == 5 ? 4 : 5;
					// the luminance scale from both ends' variance, their mean (symmetric): a bright
					// sample's own variance lets its dim neighbours take it in,
					// where the centre's alone made them refuse it and its
					// energy was lost (docs/accuracy.md, Bias)
					float il = centre ? inv_lc : inv_l2 * inversesqrt(vf + cq.a + 1e-20);
					float e = abs(ni.w - nq.w) * inv_z[r] + abs(lc - luminance(cq.rgb)) * il;
					float w = h[abs(xx)] * h[abs(yy)] * normal_weight(ni.xyz, nq.xyz) * exp2(-e);
					sc += w * cq.rgb;
					sv += w * w * cq.a;
					sw += w;
				}
			}
		o = vec4(sc / sw, sv / (sw * sw));
		if (!finite4(o))
			o = c;
	}
	imageStore(out_img, pix, (pc.q.x & SV_FLAG_FINAL) != 0u ? remodulate(pix, o.rgb) : o);
	if ((pc.q.x & SV_FLAG_WRITE_HIST) != 0u)
		imageStore(hist_cur, pix, vec4(o.rgb, imageLoad(hist_cur, pix).a));
}
