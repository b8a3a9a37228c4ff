/* test_svgf.c: the SVGF passes on lavapipe, validation on.
 *
 * Inputs are fed through the renderer's test hook (render_options
 * .svgf_test_input: a host image replaces the path tracer's radiance and
 * remodulation is a copy), so each check knows the exact signal.
 */
#include "dump.h"
#include "err.h"
#include "gpu.h"
#include "mem.h"
#include "renderer.h"
#include "scene.h"
#include "shared.h"
#include "support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static struct mem M;
static struct gpu G;
#define W 32
#define H 24

static struct render_options
opts(uint32_t mode, float alpha, uint32_t iterations)
{
	/* the filter's own checks: fixed inputs at pixel centres, no jitter and
	 * so no TAA after remodulation (test_aa.c tests those) */
	struct render_options o = {.width = W, .height = H, .spp = 1, .bounces = 4, .svgf_test_input = true,
				   .pixel_filter = PIXEL_FILTER_NONE};
	test_svgf_set(&o, mode, alpha, iterations);
	return o;
}

static double
lum(const float *c)
{
	return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

/* uniform in [0, 1) from a small LCG: reproducible across runs */
static uint32_t rng_state = 12345u;
static double
rnd(void)
{
	rng_state = rng_state * 1664525u + 1013904223u;
	return (double)(rng_state >> 8) / 16777216.0;
}

/* the last frame's mean, variance and history length (dump_read_moments) */
static const float *
moments(struct renderer *r)
{
	static float out[W * H * 4];
	return dump_read_moments(r, 0, out) == 0 ? out : NULL;
}

/* A constant image comes out unchanged, through temporal only and through
 * the whole SVGF chain (zero variance must not divide by zero). */
TEST(constant_unchanged)
{
	static const uint32_t modes[2] = {SVGF_MODE_TEMPORAL, SVGF_MODE_SVGF};
	for (int mi = 0; mi < 2; mi++) {
		struct scene s;
		scene_builtin_cornell(&M.permanent, &s);
		struct renderer r;
		struct render_options o = opts(modes[mi], 0.2f, 5);
		CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
		const float c[3] = {0.3f, 0.5f, 0.7f};
		double worst = 0;
		for (int f = 0; f < 6; f++) {
			for (uint32_t i = 0; i < W * H; i++)
				for (int k = 0; k < 4; k++)
					r.sv.test_map[i * 4 + (uint32_t)k] = k < 3 ? c[k] : 1.0f;
			CHECK(renderer_frame(&r, 0, 0) == 0, "frame");
			const float *hdr;
			CHECK(renderer_read(&r, NULL, &hdr) == 0, "read");
			for (uint32_t i = 0; i < W * H; i++)
				for (int k = 0; k < 3; k++)
					worst = fmax(worst, fabs(hdr[i * 4 + (uint32_t)k] - c[k]) / c[k]);
		}
		/* weights renormalize: only rounding of sums of <= 25 taps, a few ulps */
		CHECK(worst < 1e-5, "mode %u: constant image changed by %.3g relative", modes[mi], worst);
		renderer_destroy(&r);
	}
}

/* Static camera, alpha = 1/N: after N frames the colour is the N-frame
 * mean and the moment variance the (population) sample variance. */
static void
check_mean_variance(double base, double spread, uint32_t n, double mean_tol, double var_tol)
{
	struct scene s;
	scene_builtin_cornell(&M.permanent, &s);
	struct renderer r;
	struct render_options o = opts(SVGF_MODE_TEMPORAL, 1.0f / (float)n, 0);
	CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
	double *sum = calloc(W * H * 3, sizeof(double));
	double *lsum = calloc(W * H, sizeof(double));
	double *lsq = calloc(W * H, sizeof(double));
	float *l_all = calloc((size_t)W * H * n, sizeof(float));
	for (uint32_t f = 0; f < n; f++) {
		for (uint32_t i = 0; i < W * H; i++) {
			float *px = &r.sv.test_map[i * 4];
			double g = spread * (rnd() * 2.0 - 1.0);
			for (int k = 0; k < 3; k++) {
				px[k] = (float)(base * (1.0 + 0.1 * k) + g * (1.0 + 0.5 * k));
				sum[i * 3 + (uint32_t)k] += px[k];
			}
			px[3] = 1.0f;
			double l = lum(px);
			l_all[(size_t)i * n + f] = (float)l;
			lsum[i] += l;
		}
		CHECK(renderer_frame(&r, 0, 0) == 0, "frame");
		const float *hdr;
		CHECK(renderer_read(&r, NULL, &hdr) == 0, "read");
	}
	/* background pixels (instance id 0) keep no history: the path tracer's sky is black */
	static float ni_[W * H * 4], dm_[W * H * 4];
	CHECK(dump_read_gbuffer(&r, dm_, ni_) == 0, "ni");
	bool *sky = calloc(W * H, sizeof(bool));
	uint32_t surface = 0;
	for (uint32_t i = 0; i < W * H; i++) {
		sky[i] = ni_[i * 4 + 3] == 0.0f;
		surface += !sky[i];
	}
	CHECK(surface > W * H / 2, "only %u pixels see a surface", surface);
	const float *hdr;
	CHECK(renderer_read(&r, NULL, &hdr) == 0, "read");
	double worst_mean = 0;
	for (uint32_t i = 0; i < W * H; i++)
		for (int k = 0; k < 3 && !sky[i]; k++) {
			double m = sum[i * 3 + (uint32_t)k] / n;
			worst_mean = fmax(worst_mean, fabs(hdr[i * 4 + (uint32_t)k] - m) / fabs(m));
		}
	CHECK(worst_mean < mean_tol, "colour differs from the %u-frame mean by %.3g relative", n, worst_mean);
	const float *mom = moments(&r);
	CHECK(mom != NULL, "moments readback");
	double worst_var = 0, mean_var = 0;
	for (uint32_t i = 0; mom && i < W * H; i++) {
		if (sky[i])
			continue;
		double mu = lsum[i] / n, v = 0;
		for (uint32_t f = 0; f < n; f++)
			v += ((double)l_all[(size_t)i * n + f] - mu) * ((double)l_all[(size_t)i * n + f] - mu);
		v /= n;
		lsq[i] = v;
		mean_var += v / surface;
		worst_var = fmax(worst_var, fabs(mom[i * 4 + 1] - v) / v);
		CHECK(mom[i * 4 + 2] == (float)n, "history length %g, expected %u", mom[i * 4 + 2], n);
		if (mom[i * 4 + 2] != (float)n)
			break;
	}
	CHECK(worst_var < var_tol, "moment variance differs from the sample variance by %.3g relative", worst_var);
	printf("    base %g spread %g, %u frames: worst colour error %.2g, worst variance error %.2g (mean var %.4g)\n",
	       base, spread, n, worst_mean, worst_var, mean_var);
	free(sum);
	free(lsum);
	free(lsq);
	free(l_all);
	free(sky);
	renderer_destroy(&r);
}

TEST(exact_mean_and_variance)
{
	/* fp32 EMA over 8 terms: relative error a few 1e-7 */
	check_mean_variance(0.5, 0.4, 8, 1e-5, 1e-4);
}

TEST(bright_and_quiet)
{
	/* 1e4 +- 1: m2 - m1^2 in fp32 would lose everything (ulp of 1e8 is 8);
	 * the EMA Welford form keeps d = x - mean to ~1e-3 of 1, so 10% is loose */
	check_mean_variance(1e4, 1.0, 16, 1e-6, 0.10);
}

/* Non-finite input never reaches the output. */
TEST(nan_inf_sanitised)
{
	struct scene s;
	scene_builtin_cornell(&M.permanent, &s);
	struct renderer r;
	struct render_options o = opts(SVGF_MODE_SVGF, 0.2f, 5);
	CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
	uint32_t bad = 0;
	for (int f = 0; f < 4; f++) {
		for (uint32_t i = 0; i < W * H; i++)
			for (int k = 0; k < 4; k++) {
				float v = (float)rnd();
				if (i % 7 == 0)
					v = NAN;
				else if (i % 11 == 0)
					v = INFINITY;
				else if (i % 13 == 0)
					v = 1e6f; /* firefly above the fp16 range */
				r.sv.test_map[i * 4 + (uint32_t)k] = v;
			}
		CHECK(renderer_frame(&r, 0, 0) == 0, "frame");
		const float *hdr;
		CHECK(renderer_read(&r, NULL, &hdr) == 0, "read");
		for (uint32_t i = 0; i < W * H * 4; i++)
			if (!isfinite(hdr[i]))
				bad++;
	}
	CHECK(bad == 0, "%u non-finite output values", bad);
	renderer_destroy(&r);
}

/* Camera translated sideways by d: a point at view depth z moves by
 * d * P00 * W / (2 z) pixels (previous minus current), none vertically. */
TEST(motion_vectors)
{
	struct scene s;
	scene_builtin_cornell(&M.permanent, &s);
	struct scene_camera *c = &s.camera;
	double fw[3], up[3] = {c->up[0], c->up[1], c->up[2]}, rt[3];
	for (int k = 0; k < 3; k++)
		fw[k] = c->target[k] - c->position[k];
	rt[0] = fw[1] * up[2] - fw[2] * up[1];
	rt[1] = fw[2] * up[0] - fw[0] * up[2];
	rt[2] = fw[0] * up[1] - fw[1] * up[0];
	double rl = sqrt(rt[0] * rt[0] + rt[1] * rt[1] + rt[2] * rt[2]);
	/* 1 unit to the right per second */
	test_path_anim(&M.permanent, &c->anim, (float)(rt[0] / rl), (float)(rt[1] / rl), (float)(rt[2] / rl));
	const double t1 = 0.0625; /* d = 1/16 unit */
	struct renderer r;
	struct render_options o = opts(SVGF_MODE_TEMPORAL, 0.2f, 0);
	CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
	memset(r.sv.test_map, 0, (size_t)W * H * 16);
	CHECK(renderer_frame(&r, 0.0, 0.0) == 0, "frame 0");
	CHECK(renderer_frame(&r, t1, 0.0) == 0, "frame 1");
	CHECK(renderer_read(&r, NULL, NULL) == 0, "read");
	float *dm = malloc(W * H * 16), *ni_ = malloc(W * H * 16);
	CHECK(dump_read_gbuffer(&r, dm, ni_) == 0, "dm, ni");
	double p00 = 1.0 / tan(c->fov_y_deg * M_PI / 360.0) / ((double)W / H);
	double d = t1; /* distance moved */
	uint32_t checked = 0;
	double worst = 0;
	for (int y = 1; y < H - 1; y++)
		for (int x = 1; x < W - 1; x++) {
			uint32_t i = (uint32_t)(y * W + x);
			bool interior = ni_[i * 4 + 3] > 0;
			for (int dy = -1; dy <= 1 && interior; dy++)
				for (int dx = -1; dx <= 1; dx++) {
					uint32_t j = (uint32_t)((y + dy) * W + x + dx);
					interior = interior && ni_[j * 4 + 3] == ni_[i * 4 + 3];
				}
			if (!interior)
				continue;
			double z = dm[i * 4];
			double ex = d * p00 * W / (2.0 * z);
			double e = fmax(fabs(dm[i * 4 + 2] - ex), fabs(dm[i * 4 + 3]));
			worst = fmax(worst, e);
			checked++;
		}
	printf("    %u interior pixels, worst motion error %.3g px\n", checked, worst);
	CHECK(checked > W * H / 4, "only %u interior pixels", checked);
	CHECK(worst < 0.01, "motion differs from the analytic one by %.3g px", worst);
	free(dm);
	free(ni_);
	renderer_destroy(&r);
}

/* The traced G-buffer (--gbuffer trace: pt.rgen's primary hits) against
 * the raster pass, with the camera moving sideways, the box spinning and
 * the sphere orbiting: the same instance at each pixel centre (but for
 * pixels on an edge, where raster and ray tracing round differently), the
 * same depth to the raster's interpolation precision, normals, the side seen (the id's low bit: the
 * emission demodulation takes) and motion alike,
 * and the depth gradient alike to the difference of one-sided and
 * quad-shared (coarse) differences: 2 grad^2 / z to second order, where
 * depth changes fastest (the floor far off) half as much again from the
 * higher orders of z = 1 / (a + b x). */
TEST(traced_gbuffer_matches_raster)
{
	enum { GW = 64, GH = 48, N = GW * GH };
	static float img[2][3][N * 4]; /* source, image (dm, ni, raw id) */
	for (uint32_t src = 0; src < 2; src++) {
		struct scene s;
		scene_builtin_cornell(&M.permanent, &s);
		test_path_anim(&M.permanent, &s.camera.anim, 1, 0, 0); /* camera: 1 unit right per second */
		struct scene_instance *box = &s.instances[7], *sphere = &s.instances[6];
		box->anim = (struct scene_anim){.kind = SCENE_ANIM_SPIN, .axis = {0, 1, 0}, .speed = 3.0f};
		sphere->anim = (struct scene_anim){.kind = SCENE_ANIM_ORBIT, .axis = {0, 1, 0},
						   .center = {0, 0.33f, 0}, .speed = 2.0f};
		struct render_options o = {.width = GW, .height = GH, .spp = 1, .bounces = 1,
					   .mode = SVGF_MODE_TEMPORAL, .color_alpha = 0.2f, .moments_alpha = 0.2f,
					   .gbuffer = src ? GBUFFER_TRACE : GBUFFER_RASTER, .svgf_readback = true};
		struct renderer r;
		CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
		CHECK(r.gb.traced == (src == 1), "traced flag");
		CHECK(renderer_frame(&r, 0.0, 0.0) == 0, "frame 0");
		CHECK(renderer_frame(&r, 0.05, 0.0) == 0, "frame 1");
		CHECK(renderer_read(&r, NULL, NULL) == 0, "read");
		CHECK(dump_read_gbuffer(&r, img[src][0], img[src][1]) == 0, "read the G-buffer");
		CHECK(dump_read_image(&r, r.gb.id[GB_KEPT], img[src][2]) == 0, "read the id");
		renderer_destroy(&r);
	}
	uint32_t id_mismatch = 0, interior = 0, surface = 0;
	uint32_t side_mismatch = 0;
	double worst_z = 0, worst_n = 0, worst_mv = 0, worst_grad = 0, max_mv = 0;
	for (int y = 1; y < GH - 1; y++)
		for (int x = 1; x < GW - 1; x++) {
			uint32_t i = (uint32_t)(y * GW + x);
			float id = img[0][1][i * 4 + 3];
			if (id != img[1][1][i * 4 + 3]) {
				id_mismatch++;
				continue;
			}
			if (id == 0)
				continue; /* background in both */
			surface++;
			side_mismatch += img[0][2][i * 4] != img[1][2][i * 4];
			bool inner = true; /* 3x3 of one instance: no edge in the raster's quad */
			for (int dy = -1; dy <= 1; dy++)
				for (int dx = -1; dx <= 1; dx++) {
					uint32_t j = (uint32_t)((y + dy) * GW + x + dx);
					inner = inner && img[0][1][j * 4 + 3] == id && img[1][1][j * 4 + 3] == id;
				}
			const float *a = &img[0][0][i * 4], *b = &img[1][0][i * 4];
			const float *na = &img[0][1][i * 4], *nb = &img[1][1][i * 4];
			worst_z = fmax(worst_z, fabs(a[0] - b[0]) / a[0]);
			worst_n = fmax(worst_n, 1.0 - (na[0] * nb[0] + na[1] * nb[1] + na[2] * nb[2]));
			if (!inner)
				continue;
			interior++;
			worst_mv = fmax(worst_mv, fmax(fabs(a[2] - b[2]), fabs(a[3] - b[3])));
			max_mv = fmax(max_mv, fabs(a[2]) + fabs(a[3]));
			double second_order = 2.0 * a[1] / a[0];
			worst_grad = fmax(worst_grad, fabs(a[1] - b[1]) / (a[1] * (second_order + 1e-3) + 1e-6));
		}
	printf("    %u surface pixels, %u interior; instance differs at %u; worst: depth %.2g rel, "
	       "1 - n.n %.2g, motion %.3g px (largest %.2f px), gradient %.2f of its bound, side seen differs at %u\n",
	       surface, interior, id_mismatch, worst_z, worst_n, worst_mv, max_mv, worst_grad, side_mismatch);
	CHECK(surface > N / 2 && interior > N / 3, "too few pixels compared: %u, %u", surface, interior);
	CHECK(id_mismatch <= N / 100, "instance differs at %u pixels (edges only: at most 1%%)", id_mismatch);
	CHECK(max_mv > 1.0, "the scene did not move (%.2f px)", max_mv);
	/* raster attributes are interpolated in hardware: 1.6e-4 relative on an
	 * H100 (lavapipe 1.8e-6); the temporal pass's depth test allows 1% */
	CHECK(worst_z < 1e-3, "depth differs by %.2g relative", worst_z);
	CHECK(worst_n < 1e-3, "normals differ: 1 - n.n = %.2g", worst_n);
	CHECK(worst_mv < 0.01, "motion differs by %.3g px", worst_mv);
	CHECK(worst_grad < 1.5, "depth gradient differs by %.2f of its second-order bound", worst_grad);
	CHECK(side_mismatch == 0, "the side seen differs at %u pixels", side_mismatch);
}

/* Colour bleeding across the red wall / white back wall edge (x = -1,
 * z = -1, a vertical line in the image). Its column, from the camera
 * (0, 1, 3.9) looking down -z with P00 = 1 / (tan(fov/2) aspect): depth
 * 4.9, x_ndc = -P00 / 4.9. On the upper back wall's rows (world y 1.2 to
 * 1.9: above both boxes), the red/green ratio (linear) of a 3-pixel band
 * whose centres lie at least k pixels right of the edge, summed over rows. */
static double
red_green(const float *img, uint32_t w, uint32_t h, int k, double *edge_out)
{
	struct scene s;
	scene_builtin_cornell(&M.permanent, &s);
	double p11 = 1.0 / tan(s.camera.fov_y_deg * M_PI / 360.0), p00 = p11 * h / w;
	double dz = s.camera.position[2] + 1.0;
	double edge = (1.0 - p00 / dz) * 0.5 * w; /* pixel x of the edge line */
	int y0 = (int)ceil((1.0 - (1.9 - 1.0) * p11 / dz) * 0.5 * h);
	int y1 = (int)floor((1.0 - (1.2 - 1.0) * p11 / dz) * 0.5 * h);
	int x0 = (int)ceil(edge + k - 0.5); /* pixel centres x + 0.5 >= edge + k */
	double r = 0, g = 0;
	for (int y = y0; y <= y1; y++)
		for (int x = x0; x < x0 + 3; x++) {
			uint32_t i = (uint32_t)(y * (int)w + x) * 4;
			r += img[i];
			g += img[i + 1];
		}
	if (edge_out)
		*edge_out = edge;
	return r / g;
}

/* Cornell box at 1 spp: SVGF after 8 frames against 1 raw frame, both
 * against a 512-spp reference (64 spp x 8 accumulated frames). */
TEST(svgf_lowers_rmse)
{
	enum { RW = 48, RH = 36 };
	static uint8_t ref[RW * RH * 4], raw[RW * RH * 4], den[RW * RH * 4];
	static float ref_h[RW * RH * 4], den_h[RW * RH * 4];
	struct render_options o = {.width = RW, .height = RH, .spp = 64, .bounces = 8, .accumulate = true, .seed = 7};
	CHECK(test_render_cornell(&M, &G, &o, 8, ref, ref_h) == 0, "reference");
	o = (struct render_options){.width = RW, .height = RH, .spp = 1, .bounces = 8};
	CHECK(test_render_cornell(&M, &G, &o, 8, raw, NULL) == 0, "raw");
	test_svgf_set(&o, SVGF_MODE_SVGF, 0.2f, 5);
	CHECK(test_render_cornell(&M, &G, &o, 8, den, den_h) == 0, "svgf");
	double e_raw = test_rmse_rgba8(raw, ref, RW * RH), e_svgf = test_rmse_rgba8(den, ref, RW * RH);
	printf("    RMSE vs 512 spp (8-bit units): raw 1 spp %.2f, SVGF 8 frames x 1 spp %.2f: factor %.2f\n", e_raw,
	       e_svgf, e_raw / e_svgf);
	/* measured 2.49 (the reference's own noise is ~16 of the 31: a 4096-spp
	 * reference takes 40 s on lavapipe and gives 2.78); 2x leaves margin */
	CHECK(e_svgf * 2.0 < e_raw, "SVGF RMSE %.2f is not 2x below raw %.2f", e_svgf, e_raw);
}


/* Walls keep their colours: on the white back wall k = 2 px right of the
 * red wall (96x72: 48x36 is too coarse to tell bleeding from noise), the
 * red/green ratio of SVGF (mean over seeds 0..3, 8 frames x 1 spp each)
 * against a 256-spp reference's. Measured: SVGF -13% (it smooths the real
 * indirect red along the wall and darkens sparse samples: mean luminance
 * 0.88 of the reference's); with demodulation off and only luminance
 * edge-stopping (red radiance filtered into the white wall) +12%. Bounds:
 * no more red than the reference's + 5%, no less than -25%. */
TEST(walls_keep_colours)
{
	enum { RW = 96, RH = 72 };
	static uint8_t ldr[RW * RH * 4];
	static float ref_h[RW * RH * 4], den_h[RW * RH * 4];
	struct render_options o = {.width = RW, .height = RH, .spp = 64, .bounces = 8, .accumulate = true, .seed = 7};
	CHECK(test_render_cornell(&M, &G, &o, 4, ldr, ref_h) == 0, "reference");
	o = (struct render_options){.width = RW, .height = RH, .spp = 1, .bounces = 8, .mode = SVGF_MODE_SVGF,
				    .iterations = 5, .history_tap = 1, .color_alpha = 0.2f, .moments_alpha = 0.2f};
	const int k = 2;
	double edge, q_ref = red_green(ref_h, RW, RH, k, &edge), q = 0, lum_ref = 0, lum_den = 0;
	for (uint32_t i = 0; i < RW * RH; i++)
		lum_ref += lum(&ref_h[i * 4]);
	for (uint32_t seed = 0; seed < 4; seed++) {
		o.seed = seed;
		CHECK(test_render_cornell(&M, &G, &o, 8, ldr, den_h) == 0, "svgf seed %u", seed);
		q += red_green(den_h, RW, RH, k, NULL) / 4;
		for (uint32_t i = 0; i < RW * RH; i++)
			lum_den += lum(&den_h[i * 4]) / 4;
	}
	double rel = q / q_ref - 1.0;
	printf("    red wall edge at x = %.2f px; %d px right of it, red/green: reference %.3f, SVGF %.3f (%+.1f%%); "
	       "mean luminance SVGF / reference %.3f\n",
	       edge, k, q_ref, q, 100.0 * rel, lum_den / lum_ref);
	CHECK(rel < 0.05, "red bleeds onto the white wall: red/green %.3f vs reference %.3f", q, q_ref);
	CHECK(rel > -0.25, "the white wall lost the reference's red bounce light: %.3f vs %.3f", q, q_ref);
}

int
main(void)
{
	if (test_gpu_open(&M, 384, &G) != 0)
		return 1;
	RUN(constant_unchanged);
	RUN(exact_mean_and_variance);
	RUN(bright_and_quiet);
	RUN(nan_inf_sanitised);
	RUN(motion_vectors);
	RUN(traced_gbuffer_matches_raster);
	RUN(svgf_lowers_rmse);
	RUN(walls_keep_colours);
	return test_gpu_close(&M, &G, "test_svgf");
}
