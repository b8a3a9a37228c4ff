/* err.c: failure messages and exit-code names (see err.h). */
#include "err.h"

#include <stdio.h>

int
err_fail(int code, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	fputs("faust: ", stderr);
	vfprintf(stderr, fmt, ap);
	fputc('\n', stderr);
	va_end(ap);
	return code;
}

int
err_input(const char *file, int line, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	if (line > 0)
		fprintf(stderr, "%s:%d: ", file, line);
	else
		fprintf(stderr, "%s: ", file);
	vfprintf(stderr, fmt, ap);
	fputc('\n', stderr);
	va_end(ap);
	return FAUST_EXIT_INPUT;
}

const char *
err_exit_text(int code)
{
	switch (code) {
#define X(name, c, text) case c: return text;
	FAUST_EXIT_LIST(X)
#undef X
	default: return "unknown";
	}
}
