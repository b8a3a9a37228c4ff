/* selftest.h: `faust selftest`, the power-on self-test of a board.
 *
 * Offscreen (no display), a few seconds on lavapipe. Runs the cases of one
 * table (selftest.c, SELFTEST_CASE_LIST) in order; each checks a measured
 * value against an expected one with a stated tolerance and prints one line
 *   PASS|FAIL name: measured X, expected Y (tolerance T), N ms
 * then the total time, the memory high-water marks and
 *   selftest: N passed, N failed
 * (--json: the same as one JSON object on stdout).
 * FAUST_SELFTEST_BREAK=<case> perturbs that case's expected value so that
 * it fails: the test of the self-test proves each case can fail.
 * Does not: open a display, write files, or change the device's state
 * beyond the renders it makes.
 * Lifetime: everything a case pushes on the permanent arena is popped when
 * the case ends; the high-water marks stay.
 */
#ifndef FAUST_SELFTEST_H
#define FAUST_SELFTEST_H

#include "cli.h"
#include "gpu.h"
#include "mem.h"

/* Returns 0 when every case passed, FAUST_EXIT_FAIL when one failed, or
 * FAUST_EXIT_USAGE for an unknown FAUST_SELFTEST_BREAK case. */
int selftest_run(struct cli *c, struct mem *m, struct gpu *g);

#endif
