/* bench.c: faust bench (see bench.h). */
#include "bench.h"

#include "err.h"
#include "json.h"
#include "metrics.h"
#include "settings.h"
#include "svgf.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { COLS = RENDER_TIMER_COUNT + 1, WARMUP = 3 };

struct bench_result {
	uint32_t mode;
	uint32_t tracer;   /* enum gpu_tracer */
	uint32_t kernel;   /* enum svgf_kernel, resolved (svgf mode) */
	uint32_t iterations; /* a-trous iterations, resolved (svgf mode) */
	bool taa;           /* the TAA pass ran (--taa, on by default in temporal and svgf) */
	bool gradients;     /* the temporal-gradient passes ran (--temporal-gradients) */
	uint32_t frames;
	double med[COLS], lo[COLS], hi[COLS]; /* per pass, then the whole frame */
	double rays_per_frame;
	double mrays_per_s; /* trace pass only */
	double fps;         /* from the median whole-frame GPU time */
	double cpu_ms;      /* median process CPU time of a frame, every thread (lavapipe: its work) */
	uint32_t rounds;
	double round_ms[BENCH_MAX_ROUNDS]; /* each round's median whole-frame ms */
	double round_lo, round_hi;         /* their range: the spread across rounds */
	struct metrics_interval round_iv;  /* their 95% interval (Student's t over the rounds) */
	double vs_raw, vs_raw_lo, vs_raw_hi; /* median and range of the rounds' raw ms / this ms */
};

static const char *const mode_names[] = {"raw", "temporal", "svgf"};
static const char *const tracer_names[] = {"auto", "pipeline", "compute", "both"}; /* enum gpu_tracer */

static int
cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* One renderer's samples: its timed frames' per-pass times, over every round. */
struct run {
	struct renderer r;
	uint32_t mode;
	double *ms;  /* COLS x n */
	double *cpu; /* n: process CPU ms of each */
	double ray_sum;
	uint32_t got;
	uint64_t f;  /* frames this renderer has rendered: its own clock */
	double round_ms[BENCH_MAX_ROUNDS]; /* median whole-frame ms of each round's block */
};

/* Takes r's last completed frame into its samples (and the round's). */
static void
take_sample(struct run *u, uint32_t n, double cpu_ms, double *block, uint32_t *nb)
{
	if (!u->r.timing_ready || u->got >= n)
		return;
	u->cpu[u->got] = cpu_ms;
	double total = 0;
	for (uint32_t k = 0; k < RENDER_TIMER_COUNT; k++) {
		u->ms[(size_t)k * n + u->got] = u->r.last_ms[k];
		total += u->r.last_ms[k];
	}
	u->ms[(size_t)RENDER_TIMER_COUNT * n + u->got] = total;
	block[(*nb)++] = total;
	u->ray_sum += (double)u->r.last_rays;
	u->got++;
}

static double
median(double *v, uint32_t n)
{
	qsort(v, n, sizeof(double), cmp_double);
	return n ? (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2])) : NAN;
}

static void
summarize(struct run *u, uint32_t n, uint32_t tracer, uint32_t rounds, struct bench_result *out)
{
	memset(out, 0, sizeof(*out));
	out->mode = u->mode;
	out->tracer = tracer;
	out->kernel = u->r.sv.o.kernel;
	out->iterations = u->r.sv.o.iterations;
	out->taa = u->r.taa.enabled;
	out->gradients = u->r.ag.enabled;
	out->frames = u->got;
	out->rounds = rounds;
	for (uint32_t k = 0; k < COLS; k++) {
		double *v = u->ms + (size_t)k * n;
		qsort(v, u->got, sizeof(double), cmp_double);
		out->med[k] = v[u->got / 2];
		out->lo[k] = v[0];
		out->hi[k] = v[u->got - 1];
	}
	double r[BENCH_MAX_ROUNDS];
	memcpy(r, u->round_ms, rounds * sizeof(double));
	memcpy(out->round_ms, u->round_ms, rounds * sizeof(double));
	/* the whole frame: the median of the rounds' medians, so every round
	 * counts alike however the machine's load moved between them */
	out->med[RENDER_TIMER_COUNT] = median(r, rounds);
	out->round_lo = r[0];
	out->round_hi = r[rounds - 1];
	metrics_interval(r, rounds, &out->round_iv);
	out->rays_per_frame = u->ray_sum / u->got;
	out->mrays_per_s = out->rays_per_frame / (out->med[RENDER_TIMER_TRACE] * 1e-3) / 1e6;
	out->fps = 1000.0 / out->med[RENDER_TIMER_COUNT];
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

/* One frame of u, alone on the queue: its CPU time is its own (on lavapipe
 * the work itself, whatever else the machine runs). Returns its CPU ms. */
static int
step(struct gpu *g, const struct scene *s, struct run *u, double *cpu_ms)
{
	double c0 = cpu_now_ms();
	double t = (double)u->f * s->time_step;
	TRY(renderer_frame(&u->r, t, u->f ? t - s->time_step : 0));
	VkResult w = vkQueueWaitIdle(g->queue);
	if (w != VK_SUCCESS)
		return gpu_fail(w, "vkQueueWaitIdle", __FILE__, __LINE__);
	u->f++;
	*cpu_ms = cpu_now_ms() - c0;
	return 0;
}

/* Every mode x tracer at once, one renderer each (each keeps its own
 * history), in alternating rounds: a block of frames of each in turn,
 * --rounds times, so a shared machine's load falls on all alike. */
static int
bench_rounds(struct cli *c, struct mem *m, struct gpu *g, const struct scene *s, const uint32_t *modes,
	     const uint32_t *kernels, uint32_t nm, const uint32_t *tracers, uint32_t nt, struct bench_result *out)
{
	uint32_t nr = nm * nt, rounds = c->bench_rounds;
	uint32_t per = (c->frames + rounds - 1) / rounds, n = per * rounds;
	arena_temp t = arena_temp_begin(&m->permanent);
	struct run *runs = arena_push(&m->permanent, struct run, nr);
	double *block = arena_push(&m->permanent, double, per);
	uint32_t made = 0;
	int st = 0;
	for (; made < nr && st == 0; made++) {
		struct run *u = &runs[made];
		memset(u, 0, sizeof(*u));
		struct render_options o = c->render;
		u->mode = o.mode = modes[made / nt];
		o.tracer = tracers[made % nt];
		o.atrous_kernel = kernels[made / nt];
		/* what the loop below reaches */
		o.time_end = (double)(WARMUP + FRAME_LAG + (uint64_t)rounds * (per + FRAME_LAG)) * s->time_step;
		u->ms = arena_push(&m->permanent, double, (size_t)n * COLS);
		u->cpu = arena_push(&m->permanent, double, n);
		st = renderer_create(&u->r, g, m, s, &o);
		if (st != 0)
			break;
	}
	double cpu;
	/* warm-up (lavapipe compiles on first use), interleaved too */
	for (uint32_t f = 0; st == 0 && f < WARMUP + FRAME_LAG; f++)
		for (uint32_t i = 0; i < nr && st == 0; i++)
			st = step(g, s, &runs[i], &cpu);
	/* set up, warmed up: the host plan (frames reset the frame arena in turn) */
	size_t frame_need = 0;
	for (uint32_t i = 0; st == 0 && i < nr; i++)
		if (renderer_frame_scratch(&runs[i].r) > frame_need)
			frame_need = renderer_frame_scratch(&runs[i].r);
	if (st == 0)
		mem_fit(m, frame_need, 0);
	for (uint32_t rd = 0; st == 0 && rd < rounds; rd++)
		for (uint32_t i = 0; i < nr && st == 0; i++) {
			/* renderer_frame reads the timestamps of the frame FRAME_LAG
			 * back: the block's own frames from its FRAME_LAG-th on */
			uint32_t nb = 0;
			for (uint32_t j = 0; j < per + FRAME_LAG && st == 0; j++) {
				st = step(g, s, &runs[i], &cpu);
				if (st == 0 && j >= FRAME_LAG)
					take_sample(&runs[i], n, cpu, block, &nb);
			}
			runs[i].round_ms[rd] = median(block, nb);
		}
	for (uint32_t i = made; i-- > 0;)
		renderer_destroy(&runs[i].r);
	for (uint32_t i = 0; st == 0 && i < nr; i++)
		summarize(&runs[i], n, runs[i].r.tracer, rounds, &out[i]);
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
	case RENDER_TIMER_GRADPROJ:
	case RENDER_TIMER_GRADIENT:
		return b->gradients;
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

static void
print_table(const struct bench_result *b)
{
	printf("\nmode %s, %s tracer", mode_names[b->mode], tracer_names[b->tracer]);
	if (b->mode == SVGF_MODE_SVGF)
		printf(", %s a-trous kernel, %u iterations", settings_atrous_kernel_names[b->kernel], b->iterations);
	printf(": %u frames in %u rounds, after %u warm-up\n", b->frames, b->rounds, (unsigned)WARMUP);
	printf("  %-11s %10s %10s %10s\n", "pass", "median ms", "min ms", "max ms");
	for (uint32_t k = 0; k < COLS; k++) {
		if (k < RENDER_TIMER_COUNT && !pass_runs(b, k))
			continue;
		printf("  %-11s %10.3f %10.3f %10.3f\n", k < RENDER_TIMER_COUNT ? renderer_timer_name(k) : "frame",
		       b->med[k], b->lo[k], b->hi[k]);
	}
	printf("  frame ms per round:");
	for (uint32_t k = 0; k < b->rounds; k++)
		printf(" %.3f", b->round_ms[k]);
	printf(" (the frame row's median: theirs; mean %.3f, 95%% interval %.3f-%.3f)\n", b->round_iv.mean,
	       b->round_iv.lo, b->round_iv.hi);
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
		if (b[i].mode == SVGF_MODE_SVGF) {
			json_kv_string(&w, "atrous_kernel", settings_atrous_kernel_names[b[i].kernel]);
			json_kv_uint(&w, "iterations", b[i].iterations);
		}
		json_kv_uint(&w, "frames", b[i].frames);
		json_key(&w, "passes");
		json_object(&w, 0);
		for (uint32_t k = 0; k < RENDER_TIMER_COUNT; k++) {
			if (!pass_runs(&b[i], k))
				continue;
			json_key(&w, renderer_timer_name(k));
			json_object(&w, 0);
			json_kv_double(&w, "median_ms", b[i].med[k], "%.4f");
			json_kv_double(&w, "min_ms", b[i].lo[k], "%.4f");
			json_kv_double(&w, "max_ms", b[i].hi[k], "%.4f");
			json_end(&w);
		}
		json_end(&w);
		json_kv_double(&w, "frame_ms", b[i].med[RENDER_TIMER_COUNT], "%.4f");
		/* the rounds' mean and its 95% interval: what faust accuracy's front compares */
		json_kv_double(&w, "round_mean_ms", b[i].round_iv.mean, "%.4f");
		json_key(&w, "round_mean_ms_ci95");
		json_array(&w, 0);
		json_double(&w, b[i].round_iv.lo, "%.4f");
		json_double(&w, b[i].round_iv.hi, "%.4f");
		json_end(&w);
		json_kv_doubles(&w, "round_frame_ms", b[i].round_ms, b[i].rounds, "%.4f");
		json_kv_double(&w, "vs_raw", b[i].vs_raw, "%.4f");
		json_kv_double(&w, "vs_raw_lo", b[i].vs_raw_lo, "%.4f");
		json_kv_double(&w, "vs_raw_hi", b[i].vs_raw_hi, "%.4f");
		json_kv_double(&w, "fps", b[i].fps, "%.3f");
		json_kv_double(&w, "rays_per_frame", b[i].rays_per_frame, "%.0f");
		json_kv_double(&w, "mrays_per_s", b[i].mrays_per_s, "%.4f");
		json_kv_double(&w, "cpu_ms", b[i].cpu_ms, "%.3f");
		json_end(&w);
	}
	json_finish(&w);
}

/* vs raw, per round: raw's ms over this one's in the same round (same
 * tracer); NaN without a raw run */
static void
vs_raw(struct bench_result *res, uint32_t n, uint32_t nt)
{
	for (uint32_t i = 0; i < n; i++) {
		const struct bench_result *raw = res[i % nt].mode == SVGF_MODE_RAW ? &res[i % nt] : NULL;
		double r[BENCH_MAX_ROUNDS];
		for (uint32_t k = 0; k < res[i].rounds; k++)
			r[k] = raw ? raw->round_ms[k] / res[i].round_ms[k] : NAN;
		res[i].vs_raw = median(r, res[i].rounds);
		res[i].vs_raw_lo = r[0];
		res[i].vs_raw_hi = r[res[i].rounds - 1];
	}
}

/* "svgf 3x3": the mode, and in svgf mode the a-trous kernel */
static const char *
entry_name(const struct bench_result *b, char *buf, size_t cap)
{
	snprintf(buf, cap, "%s%s%s", mode_names[b->mode], b->mode == SVGF_MODE_SVGF ? " " : "",
		 b->mode == SVGF_MODE_SVGF ? settings_atrous_kernel_names[b->kernel] : "");
	return buf;
}

int
bench_run(struct cli *c, struct mem *m, struct gpu *g)
{
	struct scene s;
	TRY(scene_open(&m->permanent, c->scene, &s));
	/* --tracer both: pipeline and compute side by side (the device has ray tracing) */
	const uint32_t both[2] = {GPU_TRACER_PIPELINE, GPU_TRACER_COMPUTE};
	uint32_t one[1] = {c->render.tracer}, nt = c->render.tracer == GPU_TRACER_BOTH ? 2 : 1;
	const uint32_t *tracers = nt == 2 ? both : one;
	/* svgf with --atrous-kernel all: one entry a kernel, side by side */
	enum { ENTRIES = 2 + SVGF_KERNEL_LAST - SVGF_KERNEL_FIRST + 1 };
	uint32_t modes[ENTRIES], kernels[ENTRIES], nm = 0;
	for (uint32_t mode = SVGF_MODE_RAW; mode <= SVGF_MODE_SVGF; mode++) {
		if (cli_given(c, "--mode") && mode != c->render.mode)
			continue;
		bool all = mode == SVGF_MODE_SVGF && c->render.atrous_kernel == SVGF_KERNEL_ALL;
		uint32_t k0 = all ? SVGF_KERNEL_FIRST : c->render.atrous_kernel, k1 = all ? SVGF_KERNEL_LAST : k0;
		for (uint32_t k = k0; k <= k1; k++) {
			modes[nm] = mode;
			kernels[nm++] = k == SVGF_KERNEL_ALL ? SVGF_KERNEL_AUTO : k;
		}
	}
	struct bench_result res[ENTRIES * 2];
	uint32_t n = nm * nt;
	TRY(bench_rounds(c, m, g, &s, modes, kernels, nm, tracers, nt, res));
	vs_raw(res, n, nt);
	if (c->json) {
		print_json(c, g, &s, res, n);
		return 0;
	}
	printf("faust bench: %s, %s, %ux%u, %u spp, %u bounces, %s G-buffer; %u alternating rounds\n",
	       g->props.deviceName, s.name, c->render.width, c->render.height, c->render.spp, c->render.bounces,
	       c->render.gbuffer == GBUFFER_TRACE ? "traced" : "raster", c->bench_rounds);
	for (uint32_t i = 0; i < n; i++)
		print_table(&res[i]);
	/* the reference renderer's table, per tracer: the medians of the rounds;
	 * "vs raw" only where raw ran (the same tracer's raw entry) */
	bool have_raw = res[0].mode == SVGF_MODE_RAW;
	printf("\n  %-13s %-9s %10s %10s %17s %17s", "mode", "tracer", "fps", "frame ms", "rounds' range", "95% interval");
	printf(have_raw ? " %8s %15s\n" : "\n", "vs raw", "rounds' range");
	char name[32];
	for (uint32_t i = n; i-- > 0;) {
		printf("  %-13s %-9s %10.2f %10.3f %8.3f-%-8.3f %8.3f-%-8.3f", entry_name(&res[i], name, sizeof(name)),
		       tracer_names[res[i].tracer], res[i].fps, res[i].med[RENDER_TIMER_COUNT], res[i].round_lo,
		       res[i].round_hi, res[i].round_iv.lo, res[i].round_iv.hi);
		if (have_raw)
			printf(" %7.2fx %7.2f-%-7.2f", res[i].vs_raw, res[i].vs_raw_lo, res[i].vs_raw_hi);
		printf("\n");
	}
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
	 * entries come last; filter: the sum of its passes' medians */
	uint32_t base = n;
	while (base > 0 && res[base - 1].mode == SVGF_MODE_SVGF)
		base--;
	for (uint32_t i = base + nt; i < n; i++) {
		const struct bench_result *a = &res[base + (i - base) % nt], *b = &res[i];
		double fa = 0, fb = 0;
		for (uint32_t k = RENDER_TIMER_TEMPORAL; k <= RENDER_TIMER_REMODULATE; k++) {
			fa += a->med[k];
			fb += b->med[k];
		}
		printf("%s  %s vs %s kernel, %s tracer, interleaved rounds: atrous %.2fx, filter %.2fx (%.3f vs %.3f ms), "
		       "frame %.2fx\n",
		       i == base + nt ? "\n" : "", settings_atrous_kernel_names[b->kernel], settings_atrous_kernel_names[a->kernel],
		       tracer_names[b->tracer], b->med[RENDER_TIMER_ATROUS] / a->med[RENDER_TIMER_ATROUS], fb / fa, fb, fa,
		       b->med[RENDER_TIMER_COUNT] / a->med[RENDER_TIMER_COUNT]);
	}
	return 0;
}
