/* accuracy.c: faust accuracy (see accuracy.h). */
#include "accuracy.h"

#include "err.h"

int
accuracy_run(struct cli *c, struct mem *m, struct gpu *g)
{
	(void)c;
	(void)m;
	(void)g;
	return err_fail(FAUST_EXIT_USAGE, "accuracy: not built yet");
}
