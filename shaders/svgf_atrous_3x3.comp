#version 460
// svgf_atrous_3x3.comp: the a-trous iteration of svgf_atrous.comp with a 3x3
// linear spline (1/4 1/2 1/4 an axis; Q2RTX's A-SVGF filters this way):
// 9 taps for 25 (--atrous-kernel 3x3, 3x3-once).
//
// On lavapipe an image load costs several times a tap's arithmetic (a call
// into the image code, 8 lanes of gathers: README, Performance), so this
// shader counts loads: the taps are loaded first, and at step 1 they are the
// variance prefilter's 3x3 neighbours too. With the specialization constant
// SV_SC_VAR_ONCE (3x3-once) the prefilter runs at step 1 only and later
// iterations take the centre's variance, already filtered by the iterations
// before: 19 image loads a pixel an iteration where the geometry is the
// variance pass's copy (CPUs; a tap: colour, geometry), 28 from the G-buffer
// (colour, depth, normal), against 3x3's 27 / 36 and the 5x5's 59 / 84.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_EXT_shader_image_load_formatted : require // the id image (svgf_remod.glsl): r16ui or r32ui
#include "shared.h"
#include "svgf_common.glsl"
#include "svgf_remod.glsl"
#include "svgf_moments.glsl"

layout(set = 0, binding = SV_B_GB_GM, r16f) uniform readonly image2D gb_gm;
#include "svgf_geo.glsl"

layout(set = 0, binding = SV_B_IN, rgba32f) uniform readonly image2D in_img;
layout(set = 0, binding = SV_B_OUT, rgba32f) uniform writeonly image2D out_img;
layout(set = 0, binding = SV_B_HIST_CUR, rgba32f) uniform image2D hist_cur; // a: the history length (variance pass)
layout(set = 0, binding = SV_B_MOM_CUR) uniform readonly image2D mom; // SV_FLAG_VAR_DIRECT: svgf_moments.glsl

layout(constant_id = SV_SC_VAR_ONCE) const bool sc_var_once = false;

// finite, variance >= 0: the variance pass and every iteration write
// nothing else (no per-tap checks: a third of a tap's arithmetic)
vec4 load_in(ivec2 q)
{
	return imageLoad(in_img, q);
}

// The variance pass's output at q (geometry g, 0: sky); with
// SV_FLAG_VAR_DIRECT (step 1 only) the pass stored only what it filtered (under
// SV_SPATIAL_HISTORY frames of history, not sky: its own condition); the
// rest of its output is the temporal colour and variance as they are, read
// here (the colour history, the moments): two loads a tap for a store a
// pixel, and the young pixels' load is skipped where none is young.
vec4 load_in_first(ivec2 q, vec4 g)
{
	if ((pc.q.x & SV_FLAG_VAR_DIRECT) == 0u)
		return load_in(q);
	vec4 h = imageLoad(hist_cur, q);
	vec4 v = vec4(h.rgb, max(moments_unpack(imageLoad(mom, q), h.rgb).y, 0.0));
	v = finite4(v) ? v : vec4(0.0);
	if (!(h.a >= SV_SPATIAL_HISTORY || g == vec4(0.0)))
		v = load_in(q);
	return v;
}

void main()
{
	ivec2 pix = ivec2(gl_GlobalInvocationID.xy);
	if (!inside(pix))
		return;
	vec4 ni = load_geo(pix); // xyz normal, w depth; 0: sky
	vec4 c = load_in_first(pix, ni);
	vec4 o = c;
	if (ni != vec4(0.0)) {
		float grad = imageLoad(gb_gm, pix).x;
		int step = int(pc.q.y);
		// tap (x, y) at [(y + 1) * 3 + x + 1]; the centre's stays unused
		vec4 tc[9], tg[9];
		bool ok[9];
		[[unroll]] for (int yy = -1; yy <= 1; yy++)
			[[unroll]] for (int xx = -1; xx <= 1; xx++) {
				int t = (yy + 1) * 3 + xx + 1;
				ivec2 q = pix + ivec2(xx, yy) * step;
				ok[t] = (xx != 0 || yy != 0) && inside(q);
				tc[t] = vec4(0.0);
				tg[t] = vec4(0.0);
				if (ok[t]) {
					tg[t] = load_geo(q);
					tc[t] = load_in_first(q, tg[t]);
				}
			}
		// 3x3 Gaussian (1/4, 1/8, 1/16) of the variance
		float vf = c.a, vw = 1.0;
		if (step == 1 || !sc_var_once) {
			vf = 0.0;
			vw = 0.0;
			[[unroll]] for (int dy = -1; dy <= 1; dy++)
				[[unroll]] for (int dx = -1; dx <= 1; dx++) {
					int t = (dy + 1) * 3 + dx + 1;
					bool mid = dx == 0 && dy == 0;
					ivec2 q = pix + ivec2(dx, dy);
					if (mid || (step == 1 ? ok[t] : inside(q))) {
						float k = (dx == 0 ? 0.5 : 0.25) * (dy == 0 ? 0.5 : 0.25);
						vf += k * (mid ? c.a : step == 1 ? tc[t].a : load_in(q).a);
						vw += k;
					}
				}
		}
		// the luminance scale: the paper's from the centre's variance
		// (SV_FLAG_LUM_CENTRE), else from both ends' mean, as svgf_atrous.comp
		vf = max(vf / vw, 0.0);
		bool centre = (pc.q.x & SV_FLAG_LUM_CENTRE) != 0u;
		float inv_lc = ATROUS_LOG2E / (pc.p.w * sqrt(vf) + 1e-10);
		float inv_l2 = 1.4142135623730951 * ATROUS_LOG2E / pc.p.w;
		float lc = luminance(c.rgb);
		float inv_z[6];
		atrous_inv_z(grad, ni.w, step, inv_z);
		const float h[2] = float[2](0.5, 0.25);
		// the centre: weight h0^2 = 0.25 >= the sum's floor
		vec3 sc = 0.25 * c.rgb;
		float sv = 0.25 * 0.25 * c.a, sw = 0.25;
		[[unroll]] for (int yy = -1; yy <= 1; yy++)
			[[unroll]] for (int xx = -1; xx <= 1; xx++) {
				int t = (yy + 1) * 3 + xx + 1;
				if (ok[t]) {
					float il = centre ? inv_lc : inv_l2 * inversesqrt(vf + tc[t].a + 1e-20);
					float w = atrous_weight(h[abs(xx)] * h[abs(yy)], ni, tg[t], inv_z[atrous_radius_index(xx, yy)],
								lc, tc[t].rgb, il);
					sc += w * tc[t].rgb;
					sv += w * w * tc[t].a;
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
