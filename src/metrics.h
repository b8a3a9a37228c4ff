/* metrics.h: image-quality numbers for linear RGB renders.
 *
 * Images are linear RGB floats, 3 per pixel, row-major, top row first,
 * w*h pixels, no row padding. Everything is accumulated in double.
 * Does not: tone-map, clamp, or skip NaN/Inf (one NaN makes the result NaN,
 * which is what a check on a broken render wants). No state; scratch memory
 * (SSIM only) comes from the given arena and is released before returning.
 *
 * Definitions (x: test image, y: reference; n = 3*w*h samples):
 *   MSE    = sum (x-y)^2 / n;  RMSE = sqrt(MSE)
 *   relMSE = sum (x-y)^2 / (y^2 + 0.01) / n. The same as the mean of the
 *            three per-channel relMSEs, since each channel has w*h samples;
 *            eps = 0.01 keeps black reference pixels from dominating.
 *   PSNR   = 10 log10(peak^2 / MSE) dB. Linear images have no natural
 *            maximum, so peak is an argument (1.0 for [0,1] data, or the
 *            reference's white level); +inf when MSE is 0.
 *   SSIM   = Wang et al. 2004 on luminance Y = 0.2126 R + 0.7152 G + 0.0722 B
 *            (Rec. 709), 11x11 Gaussian window (sigma 1.5, normalised),
 *            C1 = (0.01 L)^2, C2 = (0.03 L)^2, mean over every window that
 *            lies inside the image (no padding): (w-10)*(h-10) windows. NaN
 *            if w or h < 11.
 *   temporal = mean |Y_t(p) - Y_{t-1}(p)| over pixels and consecutive
 *            frame pairs: how much a sequence flickers (0 for a still one).
 *   tonemap  = what resolve.comp shows at exposure 0: the ACES fit of
 *            Narkowicz (2015), clamped to [0,1], then sRGB encoding; SSIM on
 *            tonemapped values is SSIM of what a viewer sees (L = 1).
 *   interval = mean of n independent measurements and its 95% confidence
 *            interval, mean +- t(0.975, n-1) s / sqrt(n) (Student's t, s the
 *            sample standard deviation): for errors over n seeds.
 */
#ifndef FAUST_METRICS_H
#define FAUST_METRICS_H

#include "arena.h"

#include <stddef.h>
#include <stdint.h>

#define METRICS_RELMSE_EPS 1e-2
#define METRICS_SSIM_WINDOW 11 /* Wang et al.: 11x11 Gaussian, sigma 1.5 */
#define METRICS_SSIM_SIGMA 1.5

double metrics_mse(const float *x, const float *y, uint32_t w, uint32_t h);
double metrics_rmse(const float *x, const float *y, uint32_t w, uint32_t h);
/* y is the reference (its value is in the denominator). */
double metrics_relmse(const float *x, const float *y, uint32_t w, uint32_t h);
double metrics_psnr(const float *x, const float *y, uint32_t w, uint32_t h, double peak);
/* The same definition from a known MSE. */
double metrics_psnr_from_mse(double mse, double peak);
/* L: dynamic range of the luminance (1.0 for [0,1] images). */
double metrics_ssim(arena *scratch, const float *x, const float *y, uint32_t w, uint32_t h,
		    double L);
/* Rec. 709 luminance of one linear RGB pixel. */
double metrics_luminance(const float *rgb);
/* Mean absolute luminance change from frame a to frame b. */
double metrics_temporal_pair(const float *a, const float *b, uint32_t w, uint32_t h);
/* Mean of metrics_temporal_pair over frames[i-1], frames[i]; NaN if count < 2. */
double metrics_temporal(const float *const *frames, uint32_t count, uint32_t w, uint32_t h);
/* Mean luminance of the w*h image's tiles: a tx by ty grid (tile i, j
 * covers columns [i w / tx, (i + 1) w / tx)), row-major into out[tx*ty]. */
void metrics_tile_luminance(const float *x, uint32_t w, uint32_t h, uint32_t tx, uint32_t ty, double *out);
/* out = the display transform of x (linear RGB, n floats; may be x). */
void metrics_tonemap(const float *x, float *out, size_t n);

/* >>intervals */
struct metrics_interval {
	double mean, half; /* the interval is [mean - half, mean + half] */
	double lo, hi;
	uint32_t n;
};
/* t(0.975, df): the 97.5% quantile of Student's t with df degrees of
 * freedom (exact to 3 decimals up to 30, then Cornish-Fisher in 1/df). */
double metrics_t975(uint32_t df);
/* The 95% interval of x[0..n); half is NaN when n < 2. */
void metrics_interval(const double *x, uint32_t n, struct metrics_interval *out);

#endif
