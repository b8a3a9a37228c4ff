/* test_render.c: the path tracer against physics and itself, on lavapipe
 * with the validation layer on (any validation error fails the binary).
 *
 * - closed sphere (furnace-style): a camera inside a closed diffuse sphere of
 *   albedo rho emitting Le sees exactly Le * sum_{k=0..B} rho^k (every path
 *   hits the sphere at every bounce, so without Russian roulette the estimate
 *   has no variance); with Russian roulette it is unbiased: within 4 SE.
 * - the Cornell box: deterministic bytes per seed, walls keep their colours,
 *   the light is the brightest region; translated by 1e4 or scaled by 1e-3
 *   and 1e3 it renders the same image within noise; a scene without mirrors
 *   built with the mirror-free variant renders what the general variant does.
 * - 2^20 samples per pixel accumulated on the GPU match a double-precision
 *   sum of the same per-frame values on the host.
 * The furnace, the offset/scale hard cases and the drift test run with
 * each tracer (pipeline, compute); the rest with the device's default.
 */
#include "support.h"

#include "err.h"
#include "gpu.h"
#include "mem.h"
#include "meshgen.h"
#include "renderer.h"
#include "scene.h"

#include <cglm/cglm.h>
#include <stdlib.h>
#include <string.h>

static struct mem mem;
static struct gpu gpu;
static struct render_options
opts(uint32_t w, uint32_t h, uint32_t spp, uint32_t bounces)
{
	struct render_options o;
	memset(&o, 0, sizeof(o));
	o.width = w;
	o.height = h;
	o.spp = spp;
	o.bounces = bounces;
	o.tracer = test_tracer;
	return o;
}

/* Renders frames frames of s; copies the linear result (rgba) to hdr and
 * the 8-bit output to ldr (either may be NULL). Returns 0 or an exit code. */
static int
render(const struct scene *s, const struct render_options *o, uint32_t frames, float *hdr, uint8_t *ldr)
{
	arena_temp t = arena_temp_begin(&mem.permanent);
	struct renderer r;
	int st = renderer_create(&r, &gpu, &mem, s, o);
	for (uint32_t f = 0; st == 0 && f < frames; f++)
		st = renderer_frame(&r, f * s->time_step, f ? (f - 1) * s->time_step : 0);
	const uint8_t *l;
	const float *h;
	if (st == 0)
		st = renderer_read(&r, &l, &h);
	if (st == 0 && hdr)
		memcpy(hdr, h, sizeof(float) * 4 * o->width * o->height);
	if (st == 0 && ldr)
		memcpy(ldr, l, 4u * o->width * o->height);
	if (st == 0 || r.init_done)
		renderer_destroy(&r);
	arena_temp_end(t);
	return st;
}

static double
geometric(double rho, uint32_t bounces)
{
	double s = 0, p = 1;
	for (uint32_t k = 0; k <= bounces; k++, p *= rho)
		s += p;
	return s;
}

TEST(closed_sphere_matches_the_geometric_series)
{
	enum { W = 32, H = 24 };
	static float hdr[W * H * 4];
	const float rhos[2] = {0.5f, 0.8f};
	for (int i = 0; i < 2; i++) {
		double prev = 0;
		const uint32_t bounces[3] = {0, 2, 6};
		for (int b = 0; b < 3; b++) {
			struct scene s;
			scene_builtin_closed_sphere(&mem.permanent, &s, rhos[i], 2.0f);
			struct render_options o = opts(W, H, 2, bounces[b]);
			CHECK(render(&s, &o, 1, hdr, NULL) == 0, "render failed");
			double expect = 2.0 * geometric(rhos[i], bounces[b]);
			for (uint32_t c = 0; c < 3; c++) {
				double m = test_mean_channel(hdr, W * H, c, NULL);
				/* no variance: only fp32 rounding of a few products */
				CHECK_NEAR(m, expect, 1e-5 * expect);
			}
			double m = test_mean_channel(hdr, W * H, 0, NULL);
			CHECK(m > prev, "radiance must grow with bounces: B=%u gives %g after %g", bounces[b], m, prev);
			prev = m;
		}
	}
}

TEST(closed_sphere_with_russian_roulette_is_unbiased)
{
	enum { W = 48, H = 32 };
	static float hdr[W * H * 4];
	struct scene s;
	scene_builtin_closed_sphere(&mem.permanent, &s, 0.7f, 1.0f);
	struct render_options o = opts(W, H, 8, 12);
	o.russian_roulette = true;
	CHECK(render(&s, &o, 1, hdr, NULL) == 0, "render failed");
	double se, m = test_mean_channel(hdr, W * H, 1, &se);
	double expect = geometric(0.7, 12);
	CHECK(se > 0, "Russian roulette must add variance");
	CHECK(fabs(m - expect) < 4 * se, "mean %g, expected %g, standard error %g", m, expect, se);
}

/* mean of channel c over a rectangle [x0,x1)x[y0,y1) of a W-wide rgba image */
static double
region(const float *hdr, uint32_t w, uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1, int c)
{
	double s = 0;
	for (uint32_t y = y0; y < y1; y++)
		for (uint32_t x = x0; x < x1; x++)
			s += hdr[(y * w + x) * 4 + (uint32_t)c];
	return s / ((x1 - x0) * (y1 - y0));
}

TEST(cornell_is_deterministic_and_not_degenerate)
{
	enum { W = 64, H = 48 };
	static uint8_t a[W * H * 4], b[W * H * 4], c[W * H * 4];
	static float hdr[W * H * 4];
	struct scene s;
	scene_builtin_cornell(&mem.permanent, &s);
	struct render_options o = opts(W, H, 4, 8);
	o.accumulate = true;
	CHECK(render(&s, &o, 8, hdr, a) == 0, "render failed");
	CHECK(render(&s, &o, 8, NULL, b) == 0, "render failed");
	CHECK(memcmp(a, b, sizeof(a)) == 0, "same seed must give the same bytes");
	o.seed = 7;
	CHECK(render(&s, &o, 8, NULL, c) == 0, "render failed");
	CHECK(memcmp(a, c, sizeof(a)) != 0, "another seed must give other bytes");
	/* the left wall (x from 15% to 25% of the width) is red, the right green */
	uint32_t x0 = W * 15 / 100, x1 = W * 25 / 100, y0 = H * 3 / 10, y1 = H * 7 / 10;
	double lr = region(hdr, W, x0, y0, x1, y1, 0), lg = region(hdr, W, x0, y0, x1, y1, 1);
	double rr = region(hdr, W, W - x1, y0, W - x0, y1, 0), rg = region(hdr, W, W - x1, y0, W - x0, y1, 1);
	CHECK(lr > 2 * lg, "left wall red %g vs green %g", lr, lg);
	CHECK(rg > 1.5 * rr, "right wall green %g vs red %g", rg, rr);
	/* the brightest 4x2 block of the image is at the light, in the top rows */
	double best = -1;
	uint32_t by = 0;
	for (uint32_t y = 0; y + 2 <= H; y += 2)
		for (uint32_t x = 0; x + 4 <= W; x += 4) {
			double v = region(hdr, W, x, y, x + 4, y + 2, 1);
			if (v > best) {
				best = v;
				by = y;
			}
		}
	CHECK(by < H / 6, "brightest block at row %u, the light is in the top rows", by);
	CHECK(best > 5.0, "light region radiance %g", best);
}

/* Applies world' = T * world to every instance and the camera. */
static void
transform_scene(struct scene *s, float scale, float shift)
{
	mat4 t;
	glm_mat4_identity(t);
	glm_translate(t, (vec3){shift, shift, shift});
	glm_scale_uni(t, scale);
	for (uint32_t i = 0; i < s->instance_count; i++) {
		mat4 m, out;
		memcpy(m, s->instances[i].transform, sizeof(m));
		glm_mat4_mul(t, m, out);
		memcpy(s->instances[i].transform, out, sizeof(out));
	}
	for (int k = 0; k < 3; k++) {
		s->camera.position[k] = s->camera.position[k] * scale + shift;
		s->camera.target[k] = s->camera.target[k] * scale + shift;
	}
}

/* mean of channel 1 over an n x n block and the standard error of that mean */
static double
block_stats(const float *hdr, uint32_t w, uint32_t x0, uint32_t y0, uint32_t n, double *se)
{
	double s = 0, sq = 0;
	for (uint32_t y = y0; y < y0 + n; y++)
		for (uint32_t x = x0; x < x0 + n; x++) {
			double v = hdr[(y * w + x) * 4 + 1];
			s += v;
			sq += v * v;
		}
	double k = (double)n * n, mean = s / k;
	*se = sqrt(fmax(0, sq / k - mean * mean) / (k - 1));
	return mean;
}

TEST(cornell_is_the_same_at_any_scale_and_offset)
{
	enum { W = 48, H = 36, FRAMES = 12 };
	static float ref[W * H * 4], img[W * H * 4];
	struct scene s;
	scene_builtin_cornell(&mem.permanent, &s);
	struct render_options o = opts(W, H, 4, 6);
	o.accumulate = true;
	CHECK(render(&s, &o, FRAMES, ref, NULL) == 0, "render failed");
	const float scales[3] = {1e-3f, 1e3f, 1.0f};
	const float shifts[3] = {0, 0, 1e4f};
	for (int v = 0; v < 3; v++) {
		struct scene t;
		scene_builtin_cornell(&mem.permanent, &t);
		transform_scene(&t, scales[v], shifts[v]);
		o.seed = 100 + (uint32_t)v; /* independent noise: compare statistically */
		CHECK(render(&t, &o, FRAMES, img, NULL) == 0, "render failed");
		/* per 6x6-pixel block, the difference of the means in units of its
		 * standard error (from the pixels' spread): pure noise gives a mean
		 * |z| of about 0.8; acne or a light leak shifts whole regions */
		double sum_z = 0, worst = 0;
		int blocks = 0;
		for (uint32_t by = 0; by < H; by += 6)
			for (uint32_t bx = 0; bx < W; bx += 6) {
				double sa, sb;
				double a = block_stats(ref, W, bx, by, 6, &sa);
				double b = block_stats(img, W, bx, by, 6, &sb);
				double se = sqrt(sa * sa + sb * sb);
				if (se < 1e-6 && fabs(a - b) < 1e-6)
					continue; /* both black: outside the box */
				double z = fabs(a - b) / fmax(se, 1e-6);
				sum_z += z;
				blocks++;
				worst = fmax(worst, z);
			}
		CHECK(blocks > 10, "too few lit blocks (%d)", blocks);
		CHECK(sum_z / blocks < 1.3, "scale %g shift %g: mean |z| %.2f over %d blocks", scales[v], shifts[v],
		      sum_z / blocks, blocks);
		CHECK(worst < 5.5, "scale %g shift %g: worst block |z| %.2f", scales[v], shifts[v], worst);
		double ma = region(ref, W, 0, 0, W, H, 1), mb = region(img, W, 0, 0, W, H, 1);
		CHECK(fabs(ma - mb) < 0.05 * ma, "scale %g shift %g: image mean %g vs %g", scales[v], shifts[v], mb, ma);
	}
}

TEST(mirror_free_variant_renders_like_the_general_one)
{
	enum { W = 40, H = 30 };
	static float a[W * H * 4], b[W * H * 4];
	struct scene s;
	scene_builtin_cornell(&mem.permanent, &s);
	for (uint32_t i = 0; i < s.material_count; i++)
		s.materials[i].type = SCENE_MAT_DIFFUSE;
	struct scene_features f;
	scene_features_of(&s, &f);
	CHECK(!f.mirrors, "no mirrors left");
	struct render_options o = opts(W, H, 4, 6);
	o.accumulate = true;
	CHECK(render(&s, &o, 4, a, NULL) == 0, "render failed");
	o.force_general = true;
	CHECK(render(&s, &o, 4, b, NULL) == 0, "render failed");
	/* same random numbers, same paths: the branch that was dropped is never taken */
	double worst = 0;
	for (uint32_t i = 0; i < W * H * 4; i++)
		worst = fmax(worst, fabs((double)a[i] - b[i]) / (1e-3 + fabs((double)b[i])));
	CHECK(worst < 1e-4, "variants differ by %g (relative)", worst);
}

TEST(long_accumulation_does_not_drift)
{
	/* 2^20 samples per pixel: 4096 frames of 256 */
	enum { W = 2, H = 2, FRAMES = 4096, SPP = 256 };
	struct scene s;
	scene_builtin_cornell(&mem.permanent, &s);
	arena_temp t = arena_temp_begin(&mem.permanent);
	struct render_options o = opts(W, H, SPP, 2);
	o.accumulate = true;
	struct renderer r;
	CHECK(renderer_create(&r, &gpu, &mem, &s, &o) == 0, "renderer");
	double host[W * H * 4] = {0};
	int st = 0;
	for (uint32_t f = 0; f < FRAMES && st == 0; f++) {
		st = renderer_frame(&r, 0, 0);
		const float *rad;
		if (st == 0)
			st = renderer_read_radiance(&r, &rad);
		for (uint32_t i = 0; st == 0 && i < W * H * 4; i++)
			host[i] += rad[i];
	}
	const float *gpu_mean;
	if (st == 0)
		st = renderer_read(&r, NULL, &gpu_mean);
	CHECK(st == 0, "rendering failed");
	double worst = 0;
	for (uint32_t i = 0; st == 0 && i < W * H * 4; i++) {
		if (i % 4 == 3)
			continue;
		double ref = host[i] / FRAMES;
		worst = fmax(worst, fabs(gpu_mean[i] - ref) / fmax(ref, 1e-6));
	}
	printf("    2^20 spp: compensated GPU mean vs double host mean: %.3g relative\n", worst);
	/* fp32 carries 6e-8 relative; a plain fp32 sum of 4096 terms drifts to ~1e-5 */
	CHECK(worst < 1e-6, "accumulated mean drifted by %g", worst);
	renderer_destroy(&r);
	arena_temp_end(t);
}

int
main(void)
{
	if (test_gpu_open(&mem, 512, &gpu) != 0)
		return 1;
	RUN_TRACERS(closed_sphere_matches_the_geometric_series);
	RUN(closed_sphere_with_russian_roulette_is_unbiased);
	RUN(cornell_is_deterministic_and_not_degenerate);
	RUN_TRACERS(cornell_is_the_same_at_any_scale_and_offset);
	RUN(mirror_free_variant_renders_like_the_general_one);
	RUN_TRACERS(long_accumulation_does_not_drift);
	return test_gpu_close(&mem, &gpu, "test_render");
}
