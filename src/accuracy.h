/* accuracy.h: faust accuracy: what accuracy costs in time, measured.
 *
 * Runs the grid of --spp x --bounces x --nee x --mode (x --iterations x
 * --history-tap x --color-alpha x --split-lighting for the modes that use
 * them: raw takes none, temporal the alphas and the split, svgf all) on a
 * still view of frame 0. Each
 * configuration gets a fresh renderer, so frame 0 starts with no history,
 * as after a camera cut; every frame is read back (renderer_read's linear
 * output) and compared with the reference. Per configuration: GPU ms per
 * frame (sum of the per-pass timestamps, median over the frames after
 * ACCURACY_WARMUP, as faust bench does), and after --frames frames RMSE,
 * relMSE and SSIM (luminance, L = 1) against the reference, plus RMSE per
 * frame (the recovery curve).
 * Writes DIR/accuracy.csv, accuracy.json, accuracy.md (table, Pareto front
 * marked), accuracy.svg (RMSE vs GPU ms, log-log, Pareto front joined and
 * labelled) and recovery.svg (RMSE per frame since the cut). Without --ref a
 * reference (REFERENCE_DEFAULT_SPP spp, NEE on, max(32, bounces) bounces,
 * another seed) is rendered to DIR/reference.pfm, or reused from there when
 * its size and scene match.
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

int accuracy_run(struct cli *c, struct mem *m, struct gpu *g);

#endif
