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

/* A standard normal draw (Box-Muller on frand's 24-bit uniforms). */
static double
gauss(void)
{
	double u = ((double)frand() + 0x1p-25), v = (double)frand();
	return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

TEST(interval_by_hand)
{
	struct metrics_interval iv;
	const double x[3] = {1, 2, 3}; /* mean 2, s 1 */
	metrics_interval(x, 3, &iv);
	CHECK_NEAR(iv.mean, 2.0, 1e-15);
	CHECK_NEAR(iv.half, 4.303 / sqrt(3.0), 1e-12);
	CHECK_NEAR(iv.lo, 2.0 - 4.303 / sqrt(3.0), 1e-12);
	metrics_interval(x, 1, &iv);
	CHECK(iv.mean == 1.0 && isnan(iv.half), "one value: mean %g, no interval (%g)", iv.mean, iv.half);
	CHECK_NEAR(metrics_t975(7), 2.365, 1e-12);
	/* past the table: t(0.975, 60) = 2.0003, t(0.975, 1000) = 1.9623 */
	CHECK_NEAR(metrics_t975(60), 2.0003, 2e-4);
	CHECK_NEAR(metrics_t975(1000), 1.9623, 1e-4);
}

/* The sweep's RMSE interval (accuracy.c): the interval of the MSE over K
 * seeds, square-rooted. On images with known noise (the reference plus a
 * bias b plus Gaussian noise of sigma, or uniform noise of the same sigma)
 * the true RMSE is sqrt(b^2 + sigma^2); over 1000 repetitions of 8 seeds
 * the interval must hold it 95% of the time: within 3 binomial standard
 * deviations (0.0069), [0.929, 0.971]. */
TEST(interval_covers_true_rmse)
{
	enum { W = 24, H = 24, K = 8, TRIALS = 1000 };
	const double b = 0.05, sigma = 0.1, truth = sqrt(b * b + sigma * sigma);
	float *ref = image(W, H), *x = image(W, H);
	for (size_t i = 0; i < (size_t)W * H * 3; i++)
		ref[i] = (float)(i % 97) / 97.0f;
	for (int uniform = 0; uniform <= 1; uniform++) {
		uint32_t covered = 0;
		for (int t = 0; t < TRIALS; t++) {
			double mse[K];
			for (int k = 0; k < K; k++) {
				for (size_t i = 0; i < (size_t)W * H * 3; i++) {
					double e = uniform ? ((double)frand() * 2 - 1) * sigma * sqrt(3.0) : gauss() * sigma;
					x[i] = (float)((double)ref[i] + b + e);
				}
				mse[k] = metrics_mse(x, ref, W, H);
			}
			struct metrics_interval iv;
			metrics_interval(mse, K, &iv);
			covered += sqrt(fmax(iv.lo, 0)) <= truth && truth <= sqrt(iv.hi);
		}
		double rate = (double)covered / TRIALS;
		CHECK(rate >= 0.929 && rate <= 0.971, "%s noise: the 95%% interval held the true RMSE %.4f in %.3f of %d runs",
		      uniform ? "uniform" : "Gaussian", truth, rate, TRIALS);
	}
	free(ref);
	free(x);
}

TEST(tiles_and_tonemap)
{
	/* 4x2, 2x1 tiles: the left half luminance 1 (white), the right 0.5 grey */
	float *p = image(4, 2);
	for (uint32_t y = 0; y < 2; y++)
		for (uint32_t x = 0; x < 4; x++)
			for (int c = 0; c < 3; c++)
				p[(y * 4 + x) * 3 + (uint32_t)c] = x < 2 ? 1.0f : 0.5f;
	double t[2];
	metrics_tile_luminance(p, 4, 2, 2, 1, t);
	CHECK_NEAR(t[0], 1.0, 1e-6);
	CHECK_NEAR(t[1], 0.5, 1e-6);
	/* resolve.comp's transform: aces(1) = 2.54 / 3.16, then sRGB */
	float v[3] = {0.0f, 1.0f, 1e6f};
	metrics_tonemap(v, v, 3);
	CHECK_NEAR(v[0], 0.0, 0);
	CHECK_NEAR(v[1], 1.055 * pow(2.54 / 3.16, 1 / 2.4) - 0.055, 1e-6);
	CHECK_NEAR(v[2], 1.0, 1e-6);
	free(p);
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
	RUN(interval_by_hand);
	RUN(interval_covers_true_rmse);
	RUN(tiles_and_tonemap);
	return test_summary("test_metrics");
}
