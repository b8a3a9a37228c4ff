/* test_metrics: src/metrics.c against values worked out by hand and against
 * a direct (non-separable, no ring buffer) SSIM written here. */
#include "err.h"
#include "metrics.h"
#include "support.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static uint64_t seed = 12345;
static float
frand(void)
{
	seed = seed * 6364136223846793005ull + 1442695040888963407ull;
	return (float)((seed >> 40) & 0xFFFFFF) / 16777216.0f;
}

static float *
image(uint32_t w, uint32_t h)
{
	float *p = calloc((size_t)w * h * 3, sizeof(float));
	if (!p)
		exit(1);
	return p;
}

TEST(rmse_2x2_by_hand)
{
	float x[12] = {0}, y[12] = {0};
	/* differences 1, 2, 3 on pixel 0, -1 on pixel 3's blue */
	x[0] = 1, x[1] = 2, x[2] = 3;
	y[11] = 1;
	/* sum of squares 1+4+9+1 = 15 over 12 samples */
	CHECK_NEAR(metrics_mse(x, y, 2, 2), 15.0 / 12.0, 1e-15);
	CHECK_NEAR(metrics_rmse(x, y, 2, 2), sqrt(15.0 / 12.0), 1e-15);
	CHECK_NEAR(metrics_rmse(x, x, 2, 2), 0.0, 0);
}

TEST(relmse_by_hand)
{
	float x[12], y[12];
	for (int i = 0; i < 12; i++)
		x[i] = y[i] = 1.0f;
	x[0] = 2.0f;  /* 1^2 / (1 + 0.01) */
	y[5] = 0.0f;  /* x = 1 over a black reference: 1 / 0.01 = 100 */
	double want = (1.0 / 1.01 + 100.0) / 12.0;
	CHECK_NEAR(metrics_relmse(x, y, 2, 2), want, 1e-12);
	/* per-channel average == overall mean: red mean is (1/1.01)/4, green 0,
	 * blue 100/4; their average */
	double per_ch = ((1.0 / 1.01) / 4 + 0 + 100.0 / 4) / 3;
	CHECK_NEAR(metrics_relmse(x, y, 2, 2), per_ch, 1e-12);
}

TEST(psnr_of_known_mse)
{
	CHECK_NEAR(metrics_psnr_from_mse(0.01, 1.0), 20.0, 1e-12);
	CHECK_NEAR(metrics_psnr_from_mse(1e-4, 1.0), 40.0, 1e-12);
	/* peak 10: 10 log10(100 / 0.01) = 40 */
	CHECK_NEAR(metrics_psnr_from_mse(0.01, 10.0), 40.0, 1e-12);
	float x[12], y[12];
	for (int i = 0; i < 12; i++) {
		x[i] = 0.5f;
		y[i] = 0.25f; /* exact in binary: MSE = 1/16 */
	}
	CHECK_NEAR(metrics_psnr(x, y, 2, 2, 1.0), 10.0 * log10(16.0), 1e-12);
	CHECK(isinf(metrics_psnr(x, x, 2, 2, 1.0)), "identical images: PSNR not +inf");
}

/* Wang et al. directly: 2D window, five sums per window, no tricks. */
static double
ssim_direct(const float *x, const float *y, uint32_t w, uint32_t h, double L)
{
	double g[11], gs = 0;
	for (int k = 0; k < 11; k++) {
		g[k] = exp(-(k - 5) * (k - 5) / 4.5);
		gs += g[k];
	}
	double c1 = 0.0001 * L * L, c2 = 0.0009 * L * L, sum = 0;
	for (uint32_t oy = 0; oy + 11 <= h; oy++)
		for (uint32_t ox = 0; ox + 11 <= w; ox++) {
			double mx = 0, my = 0, sxx = 0, syy = 0, sxy = 0;
			for (int j = 0; j < 11; j++)
				for (int i = 0; i < 11; i++) {
					double wt = g[i] * g[j] / (gs * gs);
					size_t p = ((oy + (uint32_t)j) * (size_t)w + ox + (uint32_t)i) * 3;
					double a = metrics_luminance(x + p), b = metrics_luminance(y + p);
					mx += wt * a, my += wt * b;
					sxx += wt * a * a, syy += wt * b * b, sxy += wt * a * b;
				}
			double vx = sxx - mx * mx, vy = syy - my * my, cv = sxy - mx * my;
			sum += (2 * mx * my + c1) * (2 * cv + c2) /
			       ((mx * mx + my * my + c1) * (vx + vy + c2));
		}
	return sum / (double)((w - 10) * (h - 10));
}

TEST(ssim_identical_is_one)
{
	arena *a = test_arena(1 << 20);
	float *x = image(32, 24);
	for (size_t i = 0; i < 32 * 24 * 3; i++)
		x[i] = frand();
	size_t pos = a->pos;
	CHECK_NEAR(metrics_ssim(a, x, x, 32, 24, 1.0), 1.0, 1e-12);
	CHECK(a->pos == pos, "scratch not released: pos %zu -> %zu", pos, a->pos);
	free(x);
}

TEST(ssim_flat_offset_closed_form)
{
	/* Flat images: variances and covariance are 0, so the structure term is
	 * C2/C2 = 1 and SSIM = (2ab + C1) / (a^2 + b^2 + C1). Luminance of a grey
	 * pixel is its value (the Rec. 709 weights sum to 1). */
	arena *a = test_arena(1 << 20);
	float *x = image(16, 16), *y = image(16, 16);
	for (size_t i = 0; i < 16 * 16 * 3; i++) {
		x[i] = 0.5f;
		y[i] = 0.75f;
	}
	double c1 = 1e-4;
	double want = (2 * 0.5 * 0.75 + c1) / (0.25 + 0.5625 + c1);
	/* rounding leaves ~1e-17 variances against C2 = 9e-4 */
	CHECK_NEAR(metrics_ssim(a, x, y, 16, 16, 1.0), want, 1e-12);
	/* L = 10: C1 = 0.01 */
	double want10 = (2 * 0.5 * 0.75 + 0.01) / (0.25 + 0.5625 + 0.01);
	CHECK_NEAR(metrics_ssim(a, x, y, 16, 16, 10.0), want10, 1e-12);
	free(x);
	free(y);
}

TEST(ssim_matches_direct_formula)
{
	arena *a = test_arena(1 << 20);
	/* sizes with 1 window, a strip, and a block (exercises the ring wrap) */
	uint32_t sizes[][2] = {{11, 11}, {40, 11}, {11, 30}, {23, 37}};
	for (size_t s = 0; s < ARRAY_SIZE(sizes); s++) {
		uint32_t w = sizes[s][0], h = sizes[s][1];
		float *x = image(w, h), *y = image(w, h);
		for (size_t i = 0; i < (size_t)w * h * 3; i++) {
			x[i] = frand();
			y[i] = 0.7f * x[i] + 0.3f * frand();
		}
		double got = metrics_ssim(a, x, y, w, h, 1.0);
		double want = ssim_direct(x, y, w, h, 1.0);
		CHECK_NEAR(got, want, 1e-12);
		CHECK(got > 0.0 && got < 1.0, "%ux%u: SSIM %g of a noisy copy", w, h, got);
		CHECK_NEAR(metrics_ssim(a, y, x, w, h, 1.0), got, 1e-12); /* symmetric */
		free(x);
		free(y);
	}
	float *small = image(10, 20);
	CHECK(isnan(metrics_ssim(a, small, small, 10, 20, 1.0)), "10-wide image has an SSIM");
	free(small);
}

TEST(temporal_stability)
{
	float *f0 = image(4, 3), *f1 = image(4, 3), *f2 = image(4, 3);
	for (size_t i = 0; i < 4 * 3 * 3; i++) {
		f1[i] = 0.5f;
		f2[i] = 0.5f;
	}
	f2[0] = 1.5f; /* one red sample up by 1: luminance +0.2126 on one of 12 pixels */
	const float *seq[] = {f0, f1, f2};
	CHECK_NEAR(metrics_temporal_pair(f0, f1, 4, 3), 0.5, 1e-7);
	CHECK_NEAR(metrics_temporal_pair(f1, f2, 4, 3), 0.2126 / 12, 1e-9);
	CHECK_NEAR(metrics_temporal(seq, 3, 4, 3), (0.5 + 0.2126 / 12) / 2, 1e-7);
	CHECK(isnan(metrics_temporal(seq, 1, 4, 3)), "one frame has a temporal change");
	free(f0);
	free(f1);
	free(f2);
}

int
main(void)
{
	RUN(rmse_2x2_by_hand);
	RUN(relmse_by_hand);
	RUN(psnr_of_known_mse);
	RUN(ssim_identical_is_one);
	RUN(ssim_flat_offset_closed_form);
	RUN(ssim_matches_direct_formula);
	RUN(temporal_stability);
	return test_summary("test_metrics");
}
