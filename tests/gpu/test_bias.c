/* test_bias.c: SVGF keeps the image's brightness, on lavapipe with the
 * validation layer on (any validation error fails).
 *
 * The built-in Cornell box, 64x48, 1 spp, 4 bounces, no NEE (the sparse,
 * noisy input that darkened SVGF to 0.85 of the reference: docs/accuracy.md,
 * Bias): SEEDS runs from a camera cut each; the mean luminance of frames
 * 16 to 23 of every run, over that of a raw accumulation with NEE at the
 * same bounces (unbiased, 256 spp: its own noise is 0.3%), must be within
 * 3% with the defaults. The same runs with the filter as it was (the
 * luminance scale from the centre's variance alone, TAA's clip at 1 sigma,
 * the colour history from iteration 1) must come out below 0.93: the check
 * tells the two apart.
 */
#include "support.h"

#include "renderer.h"
#include "scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { W = 64, H = 48, N = W * H, SEEDS = 4, FIRST = 16, LAST = 23 };

static struct mem M;
static struct gpu G;

static double
mean_luminance(const float *rgba)
{
	double s = 0;
	for (uint32_t i = 0; i < N; i++)
		s += 0.2126 * rgba[i * 4] + 0.7152 * rgba[i * 4 + 1] + 0.0722 * rgba[i * 4 + 2];
	return s / N;
}

/* The mean luminance of frames FIRST..LAST over SEEDS runs of o. */
static double
svgf_mean(const struct scene *s, const struct render_options *o)
{
	struct renderer r;
	double sum = 0;
	uint32_t n = 0;
	arena_temp t = arena_temp_begin(&M.permanent);
	CHECK(renderer_create(&r, &G, &M, s, o) == 0, "renderer_create");
	for (uint32_t k = 0; k < SEEDS && !test_failed_now; k++) {
		if (k > 0)
			renderer_restart(&r, o->seed + k);
		for (uint32_t f = 0; f <= LAST && !test_failed_now; f++) {
			const float *hdr;
			CHECK(renderer_frame(&r, 0, 0) == 0 && renderer_read(&r, NULL, &hdr) == 0, "frame %u", f);
			if (f >= FIRST && !test_failed_now) {
				sum += mean_luminance(hdr);
				n++;
			}
		}
	}
	renderer_destroy(&r);
	arena_temp_end(t);
	return n ? sum / n : NAN;
}

TEST(svgf_brightness_without_nee)
{
	static float ref[N * 4];
	struct render_options o = {.width = W, .height = H, .spp = 16, .bounces = 4, .nee = true, .seed = 101,
				   .accumulate = true};
	CHECK(test_render_cornell(&M, &G, &o, 16, NULL, ref) == 0, "reference");
	double want = mean_luminance(ref);
	struct scene s;
	arena_temp t = arena_temp_begin(&M.permanent);
	CHECK(scene_open(&M.permanent, NULL, &s) == 0, "the built-in box");
	struct render_options v = {.width = W, .height = H, .spp = 1, .bounces = 4, .seed = 7};
	test_svgf_set(&v, SVGF_MODE_SVGF, 0.2f, 5);
	v.history_tap = 0; /* the default */
	double now = svgf_mean(&s, &v) / want;
	v.history_tap = 1;
	v.sigma_l_variance = SIGMA_L_CENTRE;
	v.taa_gamma = 1.0f;
	double before = svgf_mean(&s, &v) / want;
	arena_temp_end(t);
	printf("    svgf without NEE over the reference: %.4f (as it was: %.4f)\n", now, before);
	CHECK(fabs(now - 1.0) <= 0.03, "svgf brightness %.4f of the reference's, want within 3%%", now);
	CHECK(before < 0.93, "the old filter's %.4f: the check does not tell them apart", before);
}

int
main(void)
{
	if (test_gpu_open(&M, 256, &G) != 0)
		return 1;
	RUN(svgf_brightness_without_nee);
	return test_gpu_close(&M, &G, "test_bias");
}
