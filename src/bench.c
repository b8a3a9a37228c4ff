/* bench.c: faust bench (see bench.h). */
#include "bench.h"

#include "err.h"
#include "json.h"
#include "svgf.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

/* per pass, then the filter's passes together (temporal .. remodulate), then the whole frame */
enum { COL_FILTER = RENDER_TIMER_COUNT, COL_FRAME, COLS, WARMUP = 3 };

/* one renderer of a side-by-side run: its tracer and a-trous kernel */
struct variant {
	uint32_t tracer; /* enum gpu_tracer */
	uint32_t kernel; /* enum svgf_kernel */
};
#define VARIANTS_MAX (2 * (SVGF_KERNEL_LAST - SVGF_KERNEL_FIRST + 1))

struct bench_result {
	uint32_t mode;
	uint32_t tracer;   /* enum gpu_tracer */
	uint32_t kernel;   /* enum svgf_kernel, resolved */
	bool taa;           /* the TAA pass ran (--taa, on by default in temporal and svgf) */
	uint32_t frames;
	double med[COLS], lo[COLS], hi[COLS]; /* per pass, then the whole frame */
	double rays_per_frame;
	double mrays_per_s; /* trace pass only */
	double fps;         /* from the median whole-frame GPU time */
	double cpu_ms;      /* median process CPU time of a frame, every thread (lavapipe: its work) */
};

static const char *const mode_names[] = {"raw", "temporal", "svgf"};
static const char *const tracer_names[] = {"auto", "pipeline", "compute", "both"}; /* enum gpu_tracer */

static int
cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* One renderer's samples: --frames frames of per-pass times. */
struct run {
	struct renderer r;
	double *ms; /* COLS x frames */
	double *cpu; /* frames: process CPU ms of each */
	double ray_sum;
	uint32_t got;
};

/* Takes r's last completed frame (after warm-up) into its samples. */
static void
take_sample(struct run *u, uint32_t f, uint32_t n, double cpu_ms)
{
	if (f < WARMUP + FRAME_LAG || !u->r.timing_ready || u->got >= n)
		return;
	u->cpu[u->got] = cpu_ms;
	double total = 0, filter = 0;
	for (uint32_t k = 0; k < RENDER_TIMER_COUNT; k++) {
		u->ms[(size_t)k * n + u->got] = u->r.last_ms[k];
		total += u->r.last_ms[k];
		if (k >= RENDER_TIMER_TEMPORAL && k <= RENDER_TIMER_REMODULATE)
			filter += u->r.last_ms[k];
	}
	u->ms[(size_t)COL_FILTER * n + u->got] = filter;
	u->ms[(size_t)COL_FRAME * n + u->got] = total;
	u->ray_sum += (double)u->r.last_rays;
	u->got++;
}

static void
summarize(struct run *u, uint32_t n, uint32_t mode, uint32_t tracer, struct bench_result *out)
{
	memset(out, 0, sizeof(*out));
	out->mode = mode;
	out->tracer = tracer;
	out->kernel = u->r.sv.o.kernel;
	out->taa = u->r.taa.enabled;
	out->frames = u->got;
	for (uint32_t k = 0; k < COLS; k++) {
		double *v = u->ms + (size_t)k * n;
		qsort(v, u->got, sizeof(double), cmp_double);
		out->med[k] = v[u->got / 2];
		out->lo[k] = v[0];
		out->hi[k] = v[u->got - 1];
	}
	out->rays_per_frame = u->ray_sum / u->got;
	out->mrays_per_s = out->rays_per_frame / (out->med[RENDER_TIMER_TRACE] * 1e-3) / 1e6;
	out->fps = 1000.0 / out->med[COL_FRAME];
	qsort(u->cpu, u->got, sizeof(double), cmp_double);
	out->cpu_ms = u->cpu[u->got / 2];
}

static double
cpu_now_ms(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* mode with each of variants v[nt] side by side: one renderer each, their
 * frames interleaved (A, B, A, B, ...) so a shared machine's load falls on
 * all alike. */
static int
bench_mode(struct cli *c, struct mem *m, struct gpu *g, const struct scene *s, uint32_t mode,
	   const struct variant *v, uint32_t nt, struct bench_result *out)
{
	arena_temp t = arena_temp_begin(&m->permanent);
	struct run *runs = arena_push(&m->permanent, struct run, nt);
	uint32_t n = c->frames, made = 0;
	int st = 0;
	for (; made < nt && st == 0; made++) {
		struct render_options o = c->render;
		o.mode = mode;
		o.tracer = v[made].tracer;
		o.atrous_kernel = v[made].kernel;
		o.time_end = (double)(c->frames + WARMUP + FRAME_LAG) * s->time_step; /* what the loop below reaches */
		runs[made].ms = arena_push(&m->permanent, double, (size_t)n * COLS);
		runs[made].cpu = arena_push(&m->permanent, double, n);
		st = renderer_create(&runs[made].r, g, m, s, &o);
		if (st != 0)
			break;
	}
	for (uint32_t f = 0; st == 0 && runs[nt - 1].got < n; f++)
		for (uint32_t i = 0; i < nt && st == 0; i++) {
			/* each frame alone on the queue: its CPU time is its own (on
			 * lavapipe the work itself, whatever else the machine runs) */
			double c0 = cpu_now_ms();
			st = renderer_frame(&runs[i].r, f * s->time_step, f ? (f - 1) * s->time_step : 0);
			VkResult w = st == 0 ? vkQueueWaitIdle(g->queue) : VK_SUCCESS;
			if (w != VK_SUCCESS)
				st = gpu_fail(w, "vkQueueWaitIdle", __FILE__, __LINE__);
			/* renderer_frame waited for the frame FRAME_LAG back: its timings */
			take_sample(&runs[i], f, n, cpu_now_ms() - c0);
		}
	for (uint32_t i = made; i-- > 0;)
		renderer_destroy(&runs[i].r);
	for (uint32_t i = 0; st == 0 && i < nt; i++)
		summarize(&runs[i], n, mode, runs[i].r.tracer, &out[i]);
	arena_temp_end(t);
	return st;
}

/* Does b's run have pass k? (the other timestamps bracket no work) */
static bool
pass_runs(const struct bench_result *b, uint32_t k)
{
	uint32_t mode = b->mode;
	switch (k) {
	case RENDER_TIMER_TAA:
		return b->taa;
	case RENDER_TIMER_GBUFFER:
	case RENDER_TIMER_TEMPORAL:
	case RENDER_TIMER_REMODULATE:
		return mode != SVGF_MODE_RAW;
	case RENDER_TIMER_VARIANCE:
	case RENDER_TIMER_ATROUS:
		return mode == SVGF_MODE_SVGF;
	default:
		return true;
	}
}

static const char *
col_name(uint32_t k)
{
	return k < RENDER_TIMER_COUNT ? renderer_timer_name(k) : k == COL_FILTER ? "filter" : "frame";
}

static bool
col_runs(const struct bench_result *b, uint32_t k)
{
	return k < RENDER_TIMER_COUNT ? pass_runs(b, k) : k == COL_FRAME || b->mode != SVGF_MODE_RAW;
}

static void
print_table(const struct bench_result *b)
{
	printf("\nmode %s, %s tracer", mode_names[b->mode], tracer_names[b->tracer]);
	if (b->mode == SVGF_MODE_SVGF)
		printf(", %s a-trous kernel", svgf_kernel_names[b->kernel]);
	printf(": %u frames after %u warm-up\n", b->frames, (unsigned)WARMUP);
	printf("  %-11s %10s %10s %10s\n", "pass", "median ms", "min ms", "max ms");
	for (uint32_t k = 0; k < COLS; k++)
		if (col_runs(b, k))
			printf("  %-11s %10.3f %10.3f %10.3f\n", col_name(k), b->med[k], b->lo[k], b->hi[k]);
	printf("  %.2f fps, %.0f rays/frame, %.3f Mrays/s in the trace pass; %.1f ms CPU a frame\n", b->fps,
	       b->rays_per_frame, b->mrays_per_s, b->cpu_ms);
}

static void
print_json(const struct cli *c, const struct gpu *g, const struct scene *s, const struct bench_result *b,
	   uint32_t n)
{
	struct json_writer w;
	json_init(&w, stdout);
	json_object(&w, 0);
	json_kv_string(&w, "device", g->props.deviceName);
	json_kv_string(&w, "scene", s->name);
	json_kv_uint(&w, "width", c->render.width);
	json_kv_uint(&w, "height", c->render.height);
	json_kv_uint(&w, "spp", c->render.spp);
	json_kv_uint(&w, "bounces", c->render.bounces);
	json_kv_string(&w, "gbuffer", c->render.gbuffer == GBUFFER_TRACE ? "trace" : "raster");
	json_key(&w, "modes");
	json_array(&w, 0);
	for (uint32_t i = 0; i < n; i++) {
		json_object(&w, 0);
		json_kv_string(&w, "mode", mode_names[b[i].mode]);
		json_kv_string(&w, "tracer", tracer_names[b[i].tracer]);
		if (b[i].mode == SVGF_MODE_SVGF)
			json_kv_string(&w, "atrous_kernel", svgf_kernel_names[b[i].kernel]);
		json_kv_uint(&w, "frames", b[i].frames);
		json_key(&w, "passes");
		json_object(&w, 0);
		for (uint32_t k = 0; k < COL_FRAME; k++) {
			if (!col_runs(&b[i], k))
				continue;
			json_key(&w, col_name(k));
			json_object(&w, 0);
			json_kv_double(&w, "median_ms", b[i].med[k], "%.4f");
			json_kv_double(&w, "min_ms", b[i].lo[k], "%.4f");
			json_kv_double(&w, "max_ms", b[i].hi[k], "%.4f");
			json_end(&w);
		}
		json_end(&w);
		json_kv_double(&w, "frame_ms", b[i].med[COL_FRAME], "%.4f");
		json_kv_double(&w, "fps", b[i].fps, "%.3f");
		json_kv_double(&w, "rays_per_frame", b[i].rays_per_frame, "%.0f");
		json_kv_double(&w, "mrays_per_s", b[i].mrays_per_s, "%.4f");
		json_kv_double(&w, "cpu_ms", b[i].cpu_ms, "%.3f");
		json_end(&w);
	}
	json_finish(&w);
}

/* The variants a mode runs side by side: --tracer both's two tracers, and
 * in svgf mode --atrous-kernel all's kernels; returns how many. */
static uint32_t
variants(const struct cli *c, uint32_t mode, struct variant v[VARIANTS_MAX])
{
	uint32_t tracers[2] = {c->render.tracer, 0}, nt = 1;
	if (c->render.tracer == GPU_TRACER_BOTH) {
		tracers[0] = GPU_TRACER_PIPELINE;
		tracers[1] = GPU_TRACER_COMPUTE;
		nt = 2;
	}
	uint32_t k0 = c->render.atrous_kernel, k1 = k0;
	if (k0 == SVGF_KERNEL_ALL) {
		k0 = SVGF_KERNEL_FIRST;
		k1 = mode == SVGF_MODE_SVGF ? SVGF_KERNEL_LAST : k0;
	}
	uint32_t n = 0;
	for (uint32_t k = k0; k <= k1; k++)
		for (uint32_t t = 0; t < nt; t++)
			v[n++] = (struct variant){tracers[t], k};
	return n;
}

int
bench_run(struct cli *c, struct mem *m, struct gpu *g)
{
	struct scene s;
	TRY(scene_open(&m->permanent, c->scene, &s));
	struct bench_result res[3 * VARIANTS_MAX];
	uint32_t n = 0, nt = c->render.tracer == GPU_TRACER_BOTH ? 2 : 1;
	for (uint32_t mode = SVGF_MODE_RAW; mode <= SVGF_MODE_SVGF; mode++) {
		if (cli_given(c, "--mode") && mode != c->render.mode)
			continue;
		struct variant v[VARIANTS_MAX];
		uint32_t nv = variants(c, mode, v);
		TRY(bench_mode(c, m, g, &s, mode, v, nv, &res[n]));
		n += nv;
	}
	if (c->json) {
		print_json(c, g, &s, res, n);
		return 0;
	}
	printf("faust bench: %s, %s, %ux%u, %u spp, %u bounces, %s G-buffer\n", g->props.deviceName, s.name,
	       c->render.width, c->render.height, c->render.spp, c->render.bounces,
	       c->render.gbuffer == GBUFFER_TRACE ? "traced" : "raster");
	for (uint32_t i = 0; i < n; i++)
		print_table(&res[i]);
	/* the reference renderer's table, per tracer (raw: the first rows) */
	printf("\n  %-10s %-9s %-7s %10s %10s %10s %12s\n", "mode", "tracer", "kernel", "fps", "frame ms", "filter ms",
	       "vs raw");
	bool raw = !cli_given(c, "--mode") || c->render.mode == SVGF_MODE_RAW;
	for (uint32_t i = n; i-- > 0;)
		printf("  %-10s %-9s %-7s %10.2f %10.3f %10.3f %11.2fx\n", mode_names[res[i].mode],
		       tracer_names[res[i].tracer], res[i].mode == SVGF_MODE_SVGF ? svgf_kernel_names[res[i].kernel] : "-",
		       res[i].fps, res[i].med[COL_FRAME], res[i].med[COL_FILTER],
		       raw ? res[i].fps / res[i % nt].fps : 1.0);
	if (nt == 2) {
		printf("\n  compute vs pipeline, interleaved frames: trace pass rays/s");
		for (uint32_t i = 0; i < n; i += 2)
			printf(" %s %.2fx", mode_names[res[i].mode], res[i + 1].mrays_per_s / res[i].mrays_per_s);
		printf("; CPU time a frame");
		for (uint32_t i = 0; i < n; i += 2)
			printf(" %s %.2fx", mode_names[res[i].mode], res[i].cpu_ms / res[i + 1].cpu_ms);
		printf("\n");
	}
	/* kernels against the first (5x5) with the same tracer: the svgf
	 * results come last, kernel by kernel, tracers within */
	uint32_t base = n;
	while (base > 0 && res[base - 1].mode == SVGF_MODE_SVGF)
		base--;
	for (uint32_t i = base + nt; i < n; i++) {
		const struct bench_result *a = &res[base + (i - base) % nt], *b = &res[i];
		printf("%s  %s vs %s kernel, %s tracer, interleaved frames: atrous %.2fx, filter %.2fx, frame %.2fx\n",
		       i == base + nt ? "\n" : "", svgf_kernel_names[b->kernel], svgf_kernel_names[a->kernel],
		       tracer_names[b->tracer], b->med[RENDER_TIMER_ATROUS] / a->med[RENDER_TIMER_ATROUS],
		       b->med[COL_FILTER] / a->med[COL_FILTER], b->med[COL_FRAME] / a->med[COL_FRAME]);
	}
	return 0;
}
