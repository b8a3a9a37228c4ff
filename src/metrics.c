/* metrics.c: RMSE, relMSE, PSNR, SSIM, temporal stability, tiles, the tonemap,
 * intervals (see metrics.h). */
#include "metrics.h"

#include <math.h>
#include <stdbool.h>

#define WIN METRICS_SSIM_WINDOW
#define HALF 5 /* (WIN - 1) / 2 for the 11-wide window */
_Static_assert(2 * HALF + 1 == WIN, "SSIM window is 2*HALF+1 wide");

/* Mean over every channel of (x - y)^2, divided by y^2 + METRICS_RELMSE_EPS when relative. */
static double
mean_sq_err(const float *x, const float *y, uint32_t w, uint32_t h, bool relative)
{
	size_t n = (size_t)w * h * 3;
	double sum = 0;
	for (size_t i = 0; i < n; i++) {
		double d = (double)x[i] - (double)y[i];
		sum += relative ? d * d / ((double)y[i] * (double)y[i] + METRICS_RELMSE_EPS) : d * d;
	}
	return n ? sum / (double)n : 0.0;
}

double
metrics_mse(const float *x, const float *y, uint32_t w, uint32_t h)
{
	return mean_sq_err(x, y, w, h, false);
}

double
metrics_rmse(const float *x, const float *y, uint32_t w, uint32_t h)
{
	return sqrt(metrics_mse(x, y, w, h));
}

double
metrics_relmse(const float *x, const float *y, uint32_t w, uint32_t h)
{
	return mean_sq_err(x, y, w, h, true);
}

double
metrics_psnr_from_mse(double mse, double peak)
{
	if (mse == 0)
		return INFINITY;
	return 10.0 * log10(peak * peak / mse);
}

double
metrics_psnr(const float *x, const float *y, uint32_t w, uint32_t h, double peak)
{
	return metrics_psnr_from_mse(metrics_mse(x, y, w, h), peak);
}

double
metrics_luminance(const float *rgb)
{
	return 0.2126 * (double)rgb[0] + 0.7152 * (double)rgb[1] + 0.0722 * (double)rgb[2];
}

enum { Q_X, Q_Y, Q_XX, Q_YY, Q_XY, Q_COUNT }; /* the five windowed moments */

/* Horizontal pass of one image row: the five moments filtered along x for
 * every valid window start, into out[q * ow + ox]. */
static void
ssim_row(const float *xr, const float *yr, uint32_t w, const double *g, double *lx, double *ly,
	 double *out)
{
	uint32_t ow = w - (WIN - 1);
	for (uint32_t i = 0; i < w; i++) {
		lx[i] = metrics_luminance(xr + (size_t)i * 3);
		ly[i] = metrics_luminance(yr + (size_t)i * 3);
	}
	for (uint32_t ox = 0; ox < ow; ox++) {
		double m[Q_COUNT] = {0};
		for (int k = 0; k < WIN; k++) {
			double a = lx[ox + (uint32_t)k], b = ly[ox + (uint32_t)k];
			m[Q_X] += g[k] * a;
			m[Q_Y] += g[k] * b;
			m[Q_XX] += g[k] * a * a;
			m[Q_YY] += g[k] * b * b;
			m[Q_XY] += g[k] * a * b;
		}
		for (int q = 0; q < Q_COUNT; q++)
			out[(size_t)q * ow + ox] = m[q];
	}
}

double
metrics_ssim(arena *scratch, const float *x, const float *y, uint32_t w, uint32_t h, double L)
{
	if (w < WIN || h < WIN)
		return NAN;
	double g[WIN], gsum = 0;
	for (int k = 0; k < WIN; k++) {
		double d = (double)k - HALF;
		g[k] = exp(-d * d / (2 * METRICS_SSIM_SIGMA * METRICS_SSIM_SIGMA));
		gsum += g[k];
	}
	/* The 2D window is the outer product of the normalised 1D one, which is
	 * what Wang et al.'s fspecial('gaussian', 11, 1.5) gives. */
	for (int k = 0; k < WIN; k++)
		g[k] /= gsum;
	const double c1 = (0.01 * L) * (0.01 * L), c2 = (0.03 * L) * (0.03 * L);
	uint32_t ow = w - (WIN - 1), oh = h - (WIN - 1);
	size_t ring_row = (size_t)Q_COUNT * ow;

	arena_temp t = arena_temp_begin(scratch);
	double *lx = arena_push(scratch, double, w);
	double *ly = arena_push(scratch, double, w);
	/* the last WIN horizontally filtered rows: memory O(w), not O(w*h) */
	double *ring = arena_push(scratch, double, ring_row * WIN);
	double sum = 0;
	for (uint32_t row = 0; row < h; row++) {
		ssim_row(x + (size_t)row * w * 3, y + (size_t)row * w * 3, w, g, lx, ly,
			 ring + (size_t)(row % WIN) * ring_row);
		if (row < WIN - 1)
			continue;
		uint32_t oy = row - (WIN - 1);
		for (uint32_t ox = 0; ox < ow; ox++) {
			double m[Q_COUNT] = {0};
			for (uint32_t k = 0; k < WIN; k++) {
				const double *r = ring + (size_t)((oy + k) % WIN) * ring_row;
				for (int q = 0; q < Q_COUNT; q++)
					m[q] += g[k] * r[(size_t)q * ow + ox];
			}
			double mx = m[Q_X], my = m[Q_Y];
			double vx = m[Q_XX] - mx * mx, vy = m[Q_YY] - my * my, cxy = m[Q_XY] - mx * my;
			sum += ((2 * mx * my + c1) * (2 * cxy + c2)) /
			       ((mx * mx + my * my + c1) * (vx + vy + c2));
		}
	}
	arena_temp_end(t);
	return sum / ((double)ow * (double)oh);
}

double
metrics_temporal_pair(const float *a, const float *b, uint32_t w, uint32_t h)
{
	size_t n = (size_t)w * h;
	double sum = 0;
	for (size_t i = 0; i < n; i++)
		sum += fabs(metrics_luminance(b + i * 3) - metrics_luminance(a + i * 3));
	return n ? sum / (double)n : 0.0;
}

double
metrics_temporal(const float *const *frames, uint32_t count, uint32_t w, uint32_t h)
{
	if (count < 2)
		return NAN;
	double sum = 0;
	for (uint32_t i = 1; i < count; i++)
		sum += metrics_temporal_pair(frames[i - 1], frames[i], w, h);
	return sum / (double)(count - 1);
}

void
metrics_tile_luminance(const float *x, uint32_t w, uint32_t h, uint32_t tx, uint32_t ty, double *out)
{
	for (uint32_t j = 0; j < ty; j++)
		for (uint32_t i = 0; i < tx; i++) {
			uint32_t x0 = i * w / tx, x1 = (i + 1) * w / tx, y0 = j * h / ty, y1 = (j + 1) * h / ty;
			double sum = 0;
			for (uint32_t y = y0; y < y1; y++)
				for (uint32_t xx = x0; xx < x1; xx++)
					sum += metrics_luminance(x + ((size_t)y * w + xx) * 3);
			size_t n = (size_t)(x1 - x0) * (y1 - y0);
			out[j * tx + i] = n ? sum / (double)n : NAN;
		}
}

/* resolve.comp's aces() and srgb_encode(), in double */
static double
display(double v)
{
	double a = (v * (2.51 * v + 0.03)) / (v * (2.43 * v + 0.59) + 0.14);
	a = a < 0 ? 0 : a > 1 ? 1 : a;
	return a > 0.0031308 ? 1.055 * pow(a, 1.0 / 2.4) - 0.055 : a * 12.92;
}

void
metrics_tonemap(const float *x, float *out, size_t n)
{
	for (size_t i = 0; i < n; i++)
		out[i] = (float)display((double)x[i]);
}

double
metrics_t975(uint32_t df)
{
	static const double t[31] = {NAN,   12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
				     2.201, 2.179,  2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080,
				     2.074, 2.069,  2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
	if (df < 31)
		return t[df];
	/* Cornish-Fisher's expansion in 1/df, to its second term */
	const double z = 1.959964, z3 = z * z * z, z5 = z3 * z * z, d = df;
	return z + (z3 + z) / (4.0 * d) + (5 * z5 + 16 * z3 + 3 * z) / (96.0 * d * d);
}

void
metrics_interval(const double *x, uint32_t n, struct metrics_interval *out)
{
	/* two passes: the mean first, then squares about it (no cancellation) */
	double sum = 0, ss = 0;
	for (uint32_t i = 0; i < n; i++)
		sum += x[i];
	double mean = n ? sum / n : NAN;
	for (uint32_t i = 0; i < n; i++)
		ss += (x[i] - mean) * (x[i] - mean);
	out->n = n;
	out->mean = mean;
	out->half = n >= 2 ? metrics_t975(n - 1) * sqrt(ss / (n - 1) / n) : NAN;
	out->lo = mean - out->half;
	out->hi = mean + out->half;
}
