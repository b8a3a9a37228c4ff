// svgf_atrous_tiled.glsl: the a-trous iteration of svgf_atrous.glsl with
// each texel loaded once a workgroup. On lavapipe an image load costs more
// than a tap's arithmetic (a call into the image code for 8 lanes), and
// svgf_atrous.glsl loads every texel (2 ATROUS_RADIUS + 1)^2 times.
//
// A step s iteration's taps of pixel p are p + s (i, j): pixels congruent
// modulo s. A workgroup takes a 16x16 block of one such sub-lattice (phase
// gl_WorkGroupID % s, block gl_WorkGroupID / s; svgf.c dispatches s times
// ceil(ceil(size / s) / 16) groups an axis), loads the block and an apron
// of ATROUS_RADIUS into workgroup memory, and filters from there: at every
// step about (16 + 2 ATROUS_RADIUS)^2 / 256 loads a pixel and image.
// The variance prefilter needs p's direct neighbours: at step 1 they are
// in the tile; after it (ATROUS_VAR_ONCE, required here) the centre's
// variance, already filtered by the iterations before, guides alone.
#extension GL_EXT_control_flow_attributes : require
#include "shared.h"
#include "svgf_common.glsl"

#ifndef ATROUS_VAR_ONCE
#error "the tiled kernel has the variance prefilter at step 1 only"
#endif

layout(set = 0, binding = SV_B_GB_GM, rgba16f) uniform readonly image2D gb_gm;
layout(set = 0, binding = SV_B_GEO, rgba32f) uniform readonly image2D geo;
layout(set = 0, binding = SV_B_IN, rgba32f) uniform readonly image2D in_img;
layout(set = 0, binding = SV_B_OUT, rgba32f) uniform writeonly image2D out_img;
layout(set = 0, binding = SV_B_HIST_CUR, rgba32f) uniform writeonly image2D hist_cur;

#define TILE_W (PT_WORKGROUP_X + 2 * ATROUS_RADIUS)
#define TILE_H (PT_WORKGROUP_Y + 2 * ATROUS_RADIUS)
#define TILE_N (TILE_W * TILE_H)
#define GROUP_N (PT_WORKGROUP_X * PT_WORKGROUP_Y)
shared vec4 tile_c[TILE_N]; // colour, variance; variance -1: outside the image
shared vec4 tile_g[TILE_N]; // SV_B_GEO: normal, depth; 0 sky (and outside)

vec4 load_in(ivec2 q)
{
	vec4 v = imageLoad(in_img, q);
	return finite4(v) ? vec4(v.rgb, max(v.a, 0.0)) : vec4(0.0);
}

void main()
{
	int step = int(pc.q.y);
	ivec2 gid = ivec2(gl_WorkGroupID.xy);
	ivec2 phase = gid % step;
	ivec2 block = gid / step * ivec2(PT_WORKGROUP_X, PT_WORKGROUP_Y); // sub-lattice coordinates
	[[unroll]] for (int r = 0; r < (TILE_N + GROUP_N - 1) / GROUP_N; r++) {
		int i = int(gl_LocalInvocationIndex) + r * GROUP_N;
		if (i < TILE_N) {
			ivec2 q = phase + (block + ivec2(i % TILE_W, i / TILE_W) - ATROUS_RADIUS) * step;
			vec4 cq = vec4(0.0, 0.0, 0.0, -1.0), gq = vec4(0.0);
			if (inside(q)) {
				cq = load_in(q);
				gq = imageLoad(geo, q);
			}
			tile_c[i] = cq;
			tile_g[i] = gq;
		}
	}
	barrier();
	ivec2 lid = ivec2(gl_LocalInvocationID.xy);
	ivec2 pix = phase + (block + lid) * step;
	if (!inside(pix))
		return;
	int ti = (lid.y + ATROUS_RADIUS) * TILE_W + lid.x + ATROUS_RADIUS;
	vec4 c = tile_c[ti];
	vec4 ni = tile_g[ti]; // xyz normal, w depth; 0: sky
	vec4 o = c;
	if (ni != vec4(0.0)) {
		float grad = imageLoad(gb_gm, pix).x;
		// 3x3 Gaussian (1/4, 1/8, 1/16) of the variance at step 1
		float vf = c.a, vw = 1.0;
		if (step == 1) {
			vf = 0.0;
			vw = 0.0;
			[[unroll]] for (int dy = -1; dy <= 1; dy++)
				[[unroll]] for (int dx = -1; dx <= 1; dx++) {
					float a = tile_c[ti + dy * TILE_W + dx].a;
					if (a >= 0.0) {
						float k = (dx == 0 ? 0.5 : 0.25) * (dy == 0 ? 0.5 : 0.25);
						vf += k * a;
						vw += k;
					}
				}
		}
		// exp(-x) as exp2(-x log2(e)): fold log2(e) into the reciprocals
		const float LOG2E = 1.4426950408889634;
		float inv_l = LOG2E / (pc.p.w * sqrt(max(vf / vw, 0.0)) + 1e-10);
		float lc = luminance(c.rgb);
		// depth_sigma(z, grad, step * r) = a r + b for the taps' radii r
		float za = pc.p.z * grad * float(step), zb = 1e-3 * abs(ni.w) + 1e-20;
		const float radius[6] = float[6](0.0, 1.0, 1.4142135623730951, 2.0, 2.23606797749979, 2.8284271247461903);
		float inv_z[6];
		[[unroll]] for (int r = 1; r < 6; r++)
			inv_z[r] = LOG2E / (za * radius[r] + zb);
		// the centre: weight h0^2 >= the sum's floor
		vec3 sc = ATROUS_H00 * c.rgb;
		float sv = ATROUS_H00 * ATROUS_H00 * c.a, sw = ATROUS_H00;
		[[unroll]] for (int yy = -ATROUS_RADIUS; yy <= ATROUS_RADIUS; yy++)
			[[unroll]] for (int xx = -ATROUS_RADIUS; xx <= ATROUS_RADIUS; xx++) {
				if (xx == 0 && yy == 0)
					continue;
				vec4 cq = tile_c[ti + yy * TILE_W + xx];
				if (cq.a >= 0.0) {
					vec4 nq = tile_g[ti + yy * TILE_W + xx];
					int ri = xx * xx + yy * yy; // 1 2 4 5 8 -> radius index 1..5
					int r = ri == 1 ? 1 : ri == 2 ? 2 : ri == 4 ? 3 : ri == 5 ? 4 : 5;
					float e = abs(ni.w - nq.w) * inv_z[r] + abs(lc - luminance(cq.rgb)) * inv_l;
					float w = atrous_h[abs(xx)] * atrous_h[abs(yy)] * normal_weight(ni.xyz, nq.xyz) * exp2(-e);
					sc += w * cq.rgb;
					sv += w * w * cq.a;
					sw += w;
				}
			}
		o = vec4(sc / sw, sv / (sw * sw));
		if (!finite4(o))
			o = c;
	}
	imageStore(out_img, pix, o);
	if ((pc.q.x & SV_FLAG_WRITE_HIST) != 0u)
		imageStore(hist_cur, pix, vec4(o.rgb, 0.0));
}
