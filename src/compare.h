/* compare.h: `faust render --compare raw,temporal,svgf`: the same scene,
 * frames and settings rendered once per denoising mode, written side by
 * side into one image (PNG or PFM), each panel labelled with its mode.
 * Does not: change any setting but the mode; the panels are the renderer's
 * own output (tonemapped for PNG, linear for PFM).
 * Lifetime: each mode's renderer and the composite live in a temporary
 * scope of the permanent arena, released before it returns.
 */
#ifndef FAUST_COMPARE_H
#define FAUST_COMPARE_H

struct cli;
struct gpu;
struct mem;

/* Runs the comparison c->compare names into c->out. Returns 0 or an exit code
 * (FAUST_EXIT_USAGE for a bad list, FAUST_EXIT_STOPPED on a signal). */
int compare_run(struct cli *c, struct mem *m, struct gpu *g);

#endif
