/* bench.h: faust bench: what each pass costs, measured with GPU timestamps.
 *
 * For each mode (raw, temporal, svgf; or the one --mode names) a renderer
 * runs a few warm-up frames (lavapipe compiles shaders on first use), then
 * --frames frames whose per-pass GPU times give the median, minimum and
 * maximum; then the reference renderer's table: FPS of full SVGF, temporal
 * only and raw tracing, with each relative to raw. --json prints the same.
 * Does not: time the CPU side (frame pacing, presentation).
 */
#ifndef FAUST_BENCH_H
#define FAUST_BENCH_H

#include "cli.h"

int bench_run(struct cli *c, struct mem *m, struct gpu *g);

#endif
