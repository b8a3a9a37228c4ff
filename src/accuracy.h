/* accuracy.h: faust accuracy: what accuracy costs in time, measured, with
 * confidence intervals.
 *
 * Runs the grid of the swept settings (accuracy.c's dimension table:
 * --mode x --spp x --bounces x --nee x --iterations x --history-tap x
 * --color-alpha x --split-lighting x --pixel-filter x --taa; a mode takes
 * only the dimensions it uses) on a still view of frame 0. Each
 * configuration gets one renderer and runs --seeds K independent seeds of
 * --frames frames each; every seed starts at a camera cut (no history), so
 * RMSE per frame is the recovery after a cut. Every frame is read back
 * (renderer_read's linear output) and compared with the reference. Per
 * configuration: GPU ms per frame (sum of the per-pass timestamps, median
 * over every seed's frames after the first ACCURACY_WARMUP of the
 * renderer), and over the seeds' last frames the mean and 95% interval of
 * RMSE, relMSE, SSIM (luminance, L = 1), SSIM of the tonemapped images, the
 * brightness ratio to the reference (overall and per tile of a 3x3 grid),
 * and the error split into bias (the seeds' mean image against the
 * reference) and noise (the seeds' spread). The Pareto front is decided on
 * the RMSE intervals (accuracy.c, mark_pareto).
 * Writes DIR/accuracy.csv, accuracy.json, accuracy.md (table, Pareto front
 * marked), accuracy.svg (RMSE vs GPU ms, log-log, error bars, Pareto front
 * joined and labelled) and recovery.svg (RMSE per frame since the cut).
 * Without --ref a reference (--ref-spp spp, NEE and Russian roulette on,
 * --ref-bounces or max(32, bounces) bounces, a seed apart from the sweep's)
 * is rendered to DIR/reference.pfm, or reused from there when its sidecar
 * matches.
 * Does not: move the camera (the still view isolates the estimator), or
 * time the CPU side.
 * Lifetime: everything lives in the permanent arena until the command ends.
 */
#ifndef FAUST_ACCURACY_H
#define FAUST_ACCURACY_H

#include "cli.h"

#define ACCURACY_MAX_CONFIGS 256
#define ACCURACY_WARMUP 3       /* frames left out of the median (lavapipe compiles on first use) */
#define ACCURACY_DEFAULT_FRAMES 16
#define ACCURACY_DEFAULT_SEEDS 8 /* --seeds: t(0.975, 7) = 2.36, the interval within 1.7x of a known sigma's */
#define ACCURACY_MAX_SEEDS 1000
#define ACCURACY_TILES_X 3      /* the brightness ratio per region: a 3x3 grid */
#define ACCURACY_TILES_Y 3

/* --cost: what the front weighs against the error */
enum accuracy_cost {
	ACCURACY_COST_GPU, /* the per-pass GPU timestamps' sum: the device's time */
	ACCURACY_COST_CPU, /* --timing's process CPU time a frame: lavapipe's work, steadier on a shared machine */
};

int accuracy_run(struct cli *c, struct mem *m, struct gpu *g);

#endif
