/* bench.h: faust bench: what each pass costs, measured with GPU timestamps.
 *
 * Every mode (raw, temporal, svgf; or the one --mode names), with each
 * tracer of --tracer both, gets its own renderer, all made at once so each
 * keeps its own history. After a few warm-up frames each (lavapipe compiles
 * shaders on first use) they run in alternating rounds: a block of
 * --frames / --rounds frames of each in turn, --rounds times (at least 3),
 * so a shared machine's load falls on every mode alike. Per mode: the
 * per-pass GPU times' median, minimum and maximum over all its frames; the
 * whole frame's median per round, and their median and range; then the
 * reference renderer's table: FPS of full SVGF, temporal only and raw
 * tracing, and "vs raw", the median (and range) over the rounds of raw's
 * frame time over the mode's in the same round. --json prints the same.
 * Does not: time the CPU side (frame pacing, presentation).
 */
#ifndef FAUST_BENCH_H
#define FAUST_BENCH_H

#include "cli.h"

#define BENCH_MAX_ROUNDS 100
#define BENCH_DEFAULT_ROUNDS 3

int bench_run(struct cli *c, struct mem *m, struct gpu *g);

#endif
