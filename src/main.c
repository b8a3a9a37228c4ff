/* main.c: placeholder while the foundation is written. */
#include "err.h"

#include <stdio.h>

int
main(int argc, char **argv)
{
	(void)argc;
	(void)argv;
	return err_fail(FAUST_EXIT_USAGE, "not yet");
}
