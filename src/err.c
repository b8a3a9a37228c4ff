/* err.c: failure messages and exit-code names (see err.h). */
#include "err.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One line on stderr, control bytes (from input files) as \xNN. */
static void put_line(const char *prefix, const char *fmt, va_list ap) __attribute__((format(printf, 2, 0)));

static void
put_line(const char *prefix, const char *fmt, va_list ap)
{
	char buf[8192];
	int n = vsnprintf(buf, sizeof(buf), fmt, ap);
	size_t len = n < 0 ? 0 : (size_t)n < sizeof(buf) ? (size_t)n : sizeof(buf) - 1;
	char out[4 * sizeof(buf)]; /* every byte at most "\\xHH" */
	size_t o = 0;
	for (size_t i = 0; i < len; i++) {
		unsigned char c = (unsigned char)buf[i];
		if (c < 0x20 || c == 0x7f)
			o += (size_t)snprintf(out + o, sizeof(out) - o, "\\x%02x", c);
		else
			out[o++] = (char)c;
	}
	/* one call, so one write on the unbuffered stderr: a line is never
	 * interleaved with another process's (the journal, the board's log),
	 * and is not a system call per byte */
	fprintf(stderr, "%s%.*s\n", prefix, (int)o, out);
}

int
err_fail(int code, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	put_line("faust: ", fmt, ap);
	va_end(ap);
	return code;
}

int
err_input(const char *file, int line, const char *fmt, ...)
{
	char prefix[4200];
	if (line > 0)
		snprintf(prefix, sizeof(prefix), "%s:%d: ", file, line);
	else
		snprintf(prefix, sizeof(prefix), "%s: ", file);
	va_list ap;
	va_start(ap, fmt);
	put_line(prefix, fmt, ap);
	va_end(ap);
	return FAUST_EXIT_INPUT;
}

int
err_text_nul(const char *name, const uint8_t *data, size_t size)
{
	const uint8_t *nul = memchr(data, 0, size);
	if (!nul)
		return 0;
	int line = 1;
	const uint8_t *bol = data;
	for (const uint8_t *p = data; p < nul; p++)
		if (*p == '\n') {
			line++;
			bol = p + 1;
		}
	return err_input(name, line, "a NUL byte (column %zu): binary data, not a text file",
			 (size_t)(nul - bol) + 1);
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

int
err_init_step(const char *name, int code)
{
	static unsigned long steps; /* init steps made so far, this process */
	const char *env = getenv("FAUST_TEST_FAIL_INIT");
	if (!env || strtoul(env, NULL, 10) != ++steps)
		return 0;
	return err_fail(code, "init step %lu (%s) failed (FAUST_TEST_FAIL_INIT=%s)", steps, name, env);
}
