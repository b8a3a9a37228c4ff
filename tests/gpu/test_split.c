/* test_split.c: --split-lighting (direct and indirect filtered apart), on
 * lavapipe with the validation layer on (any validation error fails).
 *
 * - furnace per channel: a camera inside a closed diffuse sphere (albedo
 *   rho, emission Le) sees L = Le * sum_{k=0..B} rho^k. The direct channel
 *   (demodulated: divided by rho, the primary hit's own Le removed) holds
 *   Le * rho / rho = Le, the indirect one Le * sum_{k=1..B-1} rho^k, and
 *   the remodulated output L. Without NEE every path hits the sphere at
 *   every bounce, so the estimates have no variance: fp32 rounding only
 *   (1e-5 relative). With NEE (the sphere is the light) they are unbiased:
 *   image means within 4 standard errors of the per-pixel values (SE =
 *   spread / sqrt(pixels); a false failure once in ~16000 checks).
 * - temporal mode, static camera: the EMA is linear, so the split result
 *   equals the unsplit one up to rounding, except where the firefly clamp
 *   (nonlinear) acts on one channel and not on their sum: most pixels
 *   agree within 1e-4 relative (99% of them; measured 1725 of 1728), the
 *   image means within 0.5% (measured 0.04%).
 * - SVGF split, Cornell box, 1 spp with NEE: RMSE against a 512-spp
 *   reference is at least 2x below a raw 1-spp frame's.
 */
#include "support.h"

#include "dump.h"
#include "err.h"
#include "gpu.h"
#include "mem.h"
#include "renderer.h"
#include "scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static struct mem M;
static struct gpu G;

/* Le * sum_{k=lo..hi} rho^k (0 when hi < lo) */
static double
series(double le, double rho, int lo, int hi)
{
	double s = 0;
	for (int k = lo; k <= hi; k++)
		s += le * pow(rho, k);
	return s;
}

static bool
near(double m, double se, double expect, bool stochastic)
{
	double tol = stochastic ? 4 * se + 1e-6 * fabs(expect) : 1e-5 * fabs(expect) + 1e-6;
	return fabs(m - expect) <= tol;
}

TEST(furnace_per_channel)
{
	enum { W = 32, H = 24, N = W * H };
	static float direct[N * 4], indirect[N * 4], out[N * 4];
	/* rho exact in 8 bits (153/255, 204/255: the G-buffer's albedo, which
	 * the demodulated channels divide by) and Le in fp16 (its emission) */
	const float rhos[2] = {0.6f, 0.8f}, le = 2.0f;
	const uint32_t bounces[3] = {0, 1, 4};
	for (int nee = 0; nee < 2; nee++)
		for (int i = 0; i < 2; i++)
			for (int b = 0; b < 3; b++) {
				struct scene s;
				arena_temp t = arena_temp_begin(&M.permanent);
				scene_builtin_closed_sphere(&M.permanent, &s, rhos[i], le);
				struct render_options o = {.width = W, .height = H, .spp = nee ? 16 : 2,
							   .bounces = bounces[b], .nee = nee != 0,
							   .mode = SVGF_MODE_TEMPORAL, .color_alpha = 0.2f,
							   .moments_alpha = 0.2f, .split_lighting = true,
							   .svgf_readback = true};
				struct renderer r;
				CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
				CHECK(renderer_frame(&r, 0, 0) == 0, "frame");
				CHECK(dump_read_image(&r, r.sv.ch[SVGF_CHANNEL_DIRECT].snap_in, direct) == 0 &&
					      dump_read_image(&r, r.sv.ch[SVGF_CHANNEL_INDIRECT].snap_in, indirect) == 0,
				      "read the channels");
				const float *hdr;
				CHECK(renderer_read(&r, NULL, &hdr) == 0, "read the output");
				memcpy(out, hdr, sizeof(out));
				renderer_destroy(&r);
				arena_temp_end(t);
				int B = (int)bounces[b];
				double e_d = B >= 1 ? le : 0, e_i = series(le, rhos[i], 1, B - 1),
				       e_o = series(le, rhos[i], 0, B);
				for (uint32_t c = 0; c < 3; c++) {
					double se_d, se_i, se_o;
					double d = test_mean_channel(direct, N, c, &se_d);
					double ind = test_mean_channel(indirect, N, c, &se_i);
					double o_ = test_mean_channel(out, N, c, &se_o);
					CHECK(near(d, se_d, e_d, nee), "nee %d rho %.2f B %d: direct %.6g (SE %.2g), want %.6g",
					      nee, (double)rhos[i], B, d, se_d, e_d);
					CHECK(near(ind, se_i, e_i, nee),
					      "nee %d rho %.2f B %d: indirect %.6g (SE %.2g), want %.6g", nee,
					      (double)rhos[i], B, ind, se_i, e_i);
					CHECK(near(o_, se_o, e_o, nee), "nee %d rho %.2f B %d: output %.6g (SE %.2g), want %.6g",
					      nee, (double)rhos[i], B, o_, se_o, e_o);
				}
			}
}

static double
luminance(const float *c)
{
	return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

TEST(temporal_split_equals_unsplit)
{
	enum { W = 48, H = 36, N = W * H };
	static float a[N * 4], b[N * 4];
	struct render_options o = {.width = W, .height = H, .spp = 1, .bounces = 4, .nee = true, .seed = 3,
				   .mode = SVGF_MODE_TEMPORAL, .color_alpha = 0.2f, .moments_alpha = 0.2f};
	CHECK(test_render_cornell(&M, &G, &o, 8, NULL, a) == 0, "unsplit");
	o.split_lighting = true;
	CHECK(test_render_cornell(&M, &G, &o, 8, NULL, b) == 0, "split");
	double la = 0, lb = 0;
	uint32_t agree = 0;
	for (uint32_t i = 0; i < N; i++) {
		double x = luminance(&a[i * 4]), y = luminance(&b[i * 4]);
		la += x / N;
		lb += y / N;
		agree += fabs(x - y) <= 1e-4 * fmax(fabs(x), 1e-3);
	}
	printf("    mean luminance unsplit %.6f, split %.6f (%+.3f%%); %u of %u pixels within 1e-4\n", la, lb,
	       100.0 * (lb / la - 1.0), agree, (uint32_t)N);
	CHECK(fabs(lb / la - 1.0) < 0.005, "split mean %.6g vs unsplit %.6g", lb, la);
	CHECK(agree >= N * 99 / 100, "only %u of %u pixels agree", agree, (uint32_t)N);
}

TEST(svgf_split_lowers_rmse)
{
	enum { RW = 48, RH = 36 };
	static uint8_t ref[RW * RH * 4], raw[RW * RH * 4], den[RW * RH * 4], one[RW * RH * 4];
	struct render_options o = {.width = RW, .height = RH, .spp = 64, .bounces = 8, .nee = true,
				   .accumulate = true, .seed = 7};
	CHECK(test_render_cornell(&M, &G, &o, 8, ref, NULL) == 0, "reference");
	o = (struct render_options){.width = RW, .height = RH, .spp = 1, .bounces = 8, .nee = true};
	CHECK(test_render_cornell(&M, &G, &o, 8, raw, NULL) == 0, "raw");
	test_svgf_set(&o, SVGF_MODE_SVGF, 0.2f, 5);
	CHECK(test_render_cornell(&M, &G, &o, 8, one, NULL) == 0, "svgf");
	o.split_lighting = true;
	CHECK(test_render_cornell(&M, &G, &o, 8, den, NULL) == 0, "svgf split");
	double e_raw = test_rmse_rgba8(raw, ref, RW * RH), e_one = test_rmse_rgba8(one, ref, RW * RH);
	double e_split = test_rmse_rgba8(den, ref, RW * RH);
	printf("    RMSE vs 512 spp NEE (8-bit units): raw 1 spp %.2f, SVGF %.2f, SVGF split %.2f: factor %.2f\n",
	       e_raw, e_one, e_split, e_raw / e_split);
	CHECK(e_split * 2.0 < e_raw, "SVGF split RMSE %.2f is not 2x below raw %.2f", e_split, e_raw);
}

int
main(void)
{
	if (test_gpu_open(&M, 384, &G) != 0)
		return 1;
	RUN(furnace_per_channel);
	RUN(temporal_split_equals_unsplit);
	RUN(svgf_split_lowers_rmse);
	return test_gpu_close(&M, &G, "test_split");
}
