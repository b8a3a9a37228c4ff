/* support.c: the test harness (see support.h). */
#include "support.h"

#include "scene.h"
#include "settings.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

int test_failed_now;
int test_skipped_now;
static int passed, failed, skipped;

void
test_fail_at(const char *file, int line, const char *fmt, ...)
{
	va_list ap;
	if (!test_failed_now)
		printf("\n");
	printf("    %s:%d: ", file, line);
	va_start(ap, fmt);
	vprintf(fmt, ap);
	va_end(ap);
	printf("\n");
	test_failed_now = 1;
}

static double
seconds_of(clockid_t clock)
{
	struct timespec t;
	clock_gettime(clock, &t);
	return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

/* Each result line ends with the test's wall and CPU time (lavapipe's
 * threads included): what to trim when make test runs long. */
void
test_run(const char *name, void (*fn)(void))
{
	test_failed_now = 0;
	test_skipped_now = 0;
	fflush(stdout);
	double wall = seconds_of(CLOCK_MONOTONIC), cpu = seconds_of(CLOCK_PROCESS_CPUTIME_ID);
	fn();
	wall = seconds_of(CLOCK_MONOTONIC) - wall;
	cpu = seconds_of(CLOCK_PROCESS_CPUTIME_ID) - cpu;
	const char *result = test_failed_now ? "FAIL" : test_skipped_now ? "SKIP" : "PASS";
	if (test_failed_now)
		failed++;
	else if (test_skipped_now)
		skipped++;
	else
		passed++;
	printf("%s %s (%.1f s, %.1f s CPU)\n", result, name, wall, cpu);
	fflush(stdout);
}

uint32_t test_tracer;

void
test_run_tracers(const char *name, void (*fn)(void))
{
	static const uint32_t tracers[2] = {GPU_TRACER_PIPELINE, GPU_TRACER_COMPUTE};
	static const char *const names[2] = {"pipeline", "compute"};
	for (int i = 0; i < 2; i++) {
		char full[160];
		snprintf(full, sizeof(full), "%s [%s]", name, names[i]);
		test_tracer = tracers[i];
		test_run(full, fn);
	}
	test_tracer = GPU_TRACER_AUTO;
}

uint32_t test_kernel;

void
test_run_kernels(const char *name, void (*fn)(void))
{
	for (uint32_t k = SVGF_KERNEL_FIRST; k <= SVGF_KERNEL_LAST; k++) {
		char full[160];
		snprintf(full, sizeof(full), "%s [%s]", name, settings_atrous_kernel_names[k]);
		test_kernel = k;
		test_run(full, fn);
	}
	test_kernel = SVGF_KERNEL_AUTO;
}

int
test_summary(const char *binary)
{
	printf("%s: %d passed, %d failed, %d skipped\n", binary, passed, failed, skipped);
	return failed ? 1 : 0;
}

arena *
test_arena(size_t bytes)
{
	arena *a = malloc(sizeof(*a));
	void *mem = malloc(bytes);
	if (!a || !mem) {
		fprintf(stderr, "test_arena: out of memory\n");
		exit(1);
	}
	arena_init(a, "test", mem, bytes);
	return a;
}

int
test_sh(char *out, size_t cap, const char *fmt, ...)
{
	char cmd[4096];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(cmd, sizeof(cmd), fmt, ap);
	va_end(ap);
	strncat(cmd, " 2>&1", sizeof(cmd) - strlen(cmd) - 1);
	FILE *p = popen(cmd, "r");
	if (!p)
		return -1;
	size_t n = 0;
	if (out && cap) {
		n = fread(out, 1, cap - 1, p);
		out[n] = '\0';
	}
	char sink[4096];
	while (fread(sink, 1, sizeof(sink), p) > 0) {
	}
	int st = pclose(p);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

const char *
test_faust(void)
{
	static char path[1024];
	const char *o = getenv("O");
	snprintf(path, sizeof(path), "%s/faust", o ? o : "build/release");
	return path;
}

static char cap_buf[8192];
static FILE *cap_file;
static int cap_saved = -1;

void
test_capture_begin(void)
{
	fflush(stderr);
	cap_file = tmpfile();
	cap_saved = dup(2);
	dup2(fileno(cap_file), 2);
}

const char *
test_capture_end(void)
{
	fflush(stderr);
	dup2(cap_saved, 2);
	close(cap_saved);
	rewind(cap_file);
	size_t n = fread(cap_buf, 1, sizeof(cap_buf) - 1, cap_file);
	fclose(cap_file);
	cap_buf[n] = '\0';
	while (n > 0 && cap_buf[n - 1] == '\n')
		cap_buf[--n] = '\0';
	return cap_buf;
}

int
test_gpu_open(struct mem *m, size_t mib, struct gpu *g)
{
	if (mem_init(m, mib) != 0)
		return 1;
	struct gpu_options go = {.validate = true, .tracer = GPU_TRACER_BOTH};
	if (gpu_create(g, &m->driver, &go) != 0) {
		printf("FAIL no Vulkan device with ray tracing pipelines (is mesa-vulkan-drivers >= 24.1 installed?)\n");
		mem_finish(m);
		return 1;
	}
	return 0;
}

int
test_gpu_close(struct mem *m, struct gpu *g, const char *binary)
{
	uint32_t errors = g->validation_errors;
	int destroyed = gpu_destroy(g);
	mem_finish(m);
	if (destroyed != 0 || errors != 0) {
		printf("FAIL validation: %u validation errors\n", errors);
		return 1;
	}
	return test_summary(binary);
}

double
test_rmse_rgba8(const uint8_t *a, const uint8_t *b, uint32_t n)
{
	double s = 0;
	for (uint32_t i = 0; i < n; i++)
		for (uint32_t k = 0; k < 3; k++) {
			double d = (double)a[i * 4 + k] - b[i * 4 + k];
			s += d * d;
		}
	return sqrt(s / (3.0 * n));
}

int
test_render_cornell(struct mem *m, struct gpu *g, const struct render_options *o, uint32_t frames, uint8_t *ldr,
		    float *hdr)
{
	arena_temp t = arena_temp_begin(&m->permanent);
	struct scene s;
	scene_builtin_cornell(&m->permanent, &s);
	struct renderer r;
	int st = renderer_create(&r, g, m, &s, o);
	for (uint32_t f = 0; f < frames && st == 0; f++)
		st = renderer_frame(&r, 0, 0);
	const uint8_t *l;
	const float *h;
	if (st == 0)
		st = renderer_read(&r, &l, &h);
	if (st == 0 && ldr)
		memcpy(ldr, l, (size_t)o->width * o->height * 4);
	if (st == 0 && hdr)
		memcpy(hdr, h, (size_t)o->width * o->height * 16);
	if (st == 0 || r.init_done)
		renderer_destroy(&r);
	arena_temp_end(t);
	return st;
}

double
test_mean_channel(const float *rgba, uint32_t n, uint32_t c, double *se)
{
	double sum = 0, sq = 0;
	for (uint32_t i = 0; i < n; i++) {
		double v = rgba[i * 4 + c];
		sum += v;
		sq += v * v;
	}
	double mean = sum / n;
	if (se)
		*se = sqrt(fmax(0, sq / n - mean * mean) / (n - 1));
	return mean;
}

void
test_svgf_set(struct render_options *o, uint32_t mode, float alpha, uint32_t iterations)
{
	o->mode = mode;
	o->atrous_kernel = test_kernel;
	o->iterations = iterations;
	o->history_tap = iterations ? 1 : 0;
	o->color_alpha = alpha;
	o->moments_alpha = alpha;
}

void
test_path_anim(arena *a, struct scene_anim *anim, float dx, float dy, float dz)
{
	float *times = arena_push(a, float, 2);
	float *pos = arena_push(a, float, 6);
	times[0] = 0.0f;
	times[1] = 1.0f;
	const float keys[6] = {0, 0, 0, dx, dy, dz};
	memcpy(pos, keys, sizeof(keys));
	*anim = (struct scene_anim){.kind = SCENE_ANIM_PATH, .key_count = 2, .key_times = times, .key_pos = pos};
}
