/* err.h: faust's exit codes and the one way to report a failure.
 *
 * Every failure path prints one line on stderr, "faust: <what>", or
 * "file:line: <what>" for bad input, and returns one of these codes up to
 * main(), which exits with it. The list is an X-macro so the README table,
 * `faust --help` and the tests all read the same codes. Control bytes in
 * a message (a token from a binary file) are printed as \xNN, so a
 * message is always one printable line.
 * Does not: abort, longjmp, or allocate.
 */
#ifndef FAUST_ERR_H
#define FAUST_ERR_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#define FAUST_EXIT_LIST(X)                                                   \
	X(OK, 0, "success")                                                  \
	X(FAIL, 1, "a self-test or check failed")                            \
	X(USAGE, 2, "bad command line")                                      \
	X(INPUT, 3, "bad input file (scene, mesh, board): missing, unreadable, a directory or malformed") \
	X(VULKAN, 4, "a Vulkan call failed")                                 \
	X(MEMORY, 5, "arena or device memory too small (the message names the option)") \
	X(NO_DEVICE, 6, "no Vulkan device can run faust")                    \
	X(DISPLAY, 7, "no usable display")                                   \
	X(VALIDATION, 8, "the validation layer reported an error")           \
	X(IO, 9, "a file could not be read or written")                      \
	X(STOPPED, 10, "stopped by SIGINT or SIGTERM before the work was done")

enum faust_exit {
#define X(name, code, text) FAUST_EXIT_##name = code,
	FAUST_EXIT_LIST(X)
#undef X
};

/* Prints "faust: <fmt>" and a newline on stderr; returns code. */
int err_fail(int code, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Prints "<file>:<line>: <fmt>" (bad input); returns FAUST_EXIT_INPUT. */
int err_input(const char *file, int line, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
/* Text input (scene, OBJ, OFF): a NUL byte is binary data, reported as
 * such with its line ("name:line: a NUL byte (column C): ..."); returns
 * FAUST_EXIT_INPUT, or 0 when there is none. */
int err_text_nul(const char *name, const uint8_t *data, size_t size);
/* The table's text for an exit code, for --help. */
const char *err_exit_text(int code);
/* Test hook, called by every init step once it has made its objects, with
 * its name and the code a failure there exits with. With the environment
 * variable FAUST_TEST_FAIL_INIT=N the Nth call of the process (1-based, in
 * init order: gpu_create's steps, presentation's open, the renderer's
 * init_steps[], presentation's create) says "init step N (name) failed"
 * and returns code, as if the step's last call had failed; every other
 * call returns 0. tests/cli/teardown.sh runs every N under --validate. */
int err_init_step(const char *name, int code);

/* Propagate a non-zero status. */
#define TRY(expr)                                                            \
	do {                                                                 \
		int try_status_ = (expr);                                    \
		if (try_status_ != 0)                                        \
			return try_status_;                                  \
	} while (0)

#define ARRAY_SIZE(a) (sizeof(a) / sizeof((a)[0]))

/* A name table from an X-macro list X(id, text) whose enum counts from 0 in
 * the list's order, and the lookup every such table shares ("?" past the end):
 *   static const char *const names[] = {GPUMEM_PASS_LIST(X_NAME)};
 *   return NAME_AT(names, pass); */
#define X_NAME(id, text) text,
#define NAME_AT(names, i) ((size_t)(i) < ARRAY_SIZE(names) ? (names)[i] : "?")

#endif
