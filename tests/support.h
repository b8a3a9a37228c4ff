/* support.h: the small test harness every test binary uses.
 *
 *   TEST(name) { CHECK(x == 1, "x is %d", x); CHECK_NEAR(a, b, tol); }
 *   int main(void) { RUN(name); ...; return test_summary("file"); }
 *
 * Each binary prints "PASS name (wall s, CPU s)" or a failure's file:line: reason
 * lines then "FAIL name (...)", and
 * ends with "<binary>: N passed, N failed" (tests/run-all adds them up).
 * A test that cannot run calls SKIP("reason"), which prints a skip line.
 */
#ifndef FAUST_TEST_SUPPORT_H
#define FAUST_TEST_SUPPORT_H

#include "arena.h"
#include "gpu.h"
#include "mem.h"
#include "renderer.h"

#include <math.h>
#include <stdio.h>

extern int test_failed_now;
extern int test_skipped_now;
void test_fail_at(const char *file, int line, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
void test_run(const char *name, void (*fn)(void));
int test_summary(const char *binary);

#define TEST(name) static void name(void)
#define RUN(name) test_run(#name, name)
/* Runs the test once per tracer, test_tracer set to each (GPU tests that
 * render through render_options.tracer = test_tracer). */
#define RUN_TRACERS(name) test_run_tracers(#name, name)
extern uint32_t test_tracer; /* enum gpu_tracer: GPU_TRACER_AUTO (the device's) outside RUN_TRACERS */
void test_run_tracers(const char *name, void (*fn)(void));
/* Runs the test once per a-trous kernel (svgf.h), test_kernel set to each
 * (test_svgf_set puts it in render_options.atrous_kernel). */
#define RUN_KERNELS(name) test_run_kernels(#name, name)
extern uint32_t test_kernel; /* enum svgf_kernel: SVGF_KERNEL_AUTO (the device's) outside RUN_KERNELS */
void test_run_kernels(const char *name, void (*fn)(void));
#define CHECK(cond, ...)                                                     \
	do {                                                                 \
		if (!(cond))                                                 \
			test_fail_at(__FILE__, __LINE__, __VA_ARGS__);       \
	} while (0)
#define CHECK_NEAR(a, b, tol)                                                \
	do {                                                                 \
		double a_ = (double)(a), b_ = (double)(b), t_ = (double)(tol); \
		if (!(fabs(a_ - b_) <= t_))                                  \
			test_fail_at(__FILE__, __LINE__, "%s = %.9g, expected %s = %.9g within %.3g", \
				     #a, a_, #b, b_, t_);                    \
	} while (0)
#define SKIP(...)                                                            \
	do {                                                                 \
		printf("SKIP: ");                                            \
		printf(__VA_ARGS__);                                         \
		printf("\n");                                                \
		test_skipped_now = 1;                                        \
		return;                                                      \
	} while (0)

/* An arena over malloc'ed memory (tests may use libc; src/ may not). */
arena *test_arena(size_t bytes);
/* Runs a shell command, captures stdout+stderr (truncated to cap) and
 * returns its exit status (or -1). */
int test_sh(char *out, size_t cap, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
/* Captures what is written to fd 2 between begin and end (a temp file);
 * end returns it without trailing newlines (valid until the next end). */
void test_capture_begin(void);
const char *test_capture_end(void);
/* The faust binary under test: $O/faust (O set by tests/run-all). */
const char *test_faust(void);

/* GPU tests: mem_init(mib) and a device with the validation layer on, on
 * which both tracers run (GPU_TRACER_BOTH; its default is the auto rule's).
 * lavapipe is a dependency: no device prints a FAIL line and returns
 * nonzero (the binary fails; it does not skip). */
int test_gpu_open(struct mem *m, size_t mib, struct gpu *g);
/* gpu_destroy (any validation error fails the binary), mem_finish, then
 * test_summary(binary)'s status. */
int test_gpu_close(struct mem *m, struct gpu *g, const char *binary);
/* SVGF settings on o: mode, both alphas, iterations and the paper's history
 * tap (1; 0 without iterations). */
void test_svgf_set(struct render_options *o, uint32_t mode, float alpha, uint32_t iterations);
/* anim: a straight path from the base transform, moving d per second
 * (keys at t = 0 and 1, allocated in a). */
void test_path_anim(arena *a, struct scene_anim *anim, float dx, float dy, float dz);
/* Renders frames frames of the built-in Cornell box (time 0: a static
 * view) with o, then copies the last frame's rgba8 output to ldr and its
 * linear rgba32f result to hdr (either may be NULL). The scene lives in a
 * temporary scope of m's permanent arena. Returns renderer's status. */
int test_render_cornell(struct mem *m, struct gpu *g, const struct render_options *o, uint32_t frames, uint8_t *ldr,
			float *hdr);
/* Mean of channel c over n rgba32f pixels; *se (if not NULL): the standard
 * error of that mean, from the pixels' spread. */
double test_mean_channel(const float *rgba, uint32_t n, uint32_t c, double *se);
/* RMSE of two rgba8 images over their colour channels, in 8-bit units. */
double test_rmse_rgba8(const uint8_t *a, const uint8_t *b, uint32_t n);

#endif
