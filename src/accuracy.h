/* accuracy.h: faust accuracy: what accuracy costs in time, measured.
 * (stub; filled in below) */
#ifndef FAUST_ACCURACY_H
#define FAUST_ACCURACY_H

#include "cli.h"

int accuracy_run(struct cli *c, struct mem *m, struct gpu *g);

#endif
