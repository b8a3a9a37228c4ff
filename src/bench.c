/* bench.c: faust bench (see bench.h). */
#include "bench.h"

#include "err.h"
#include "json.h"
#include "svgf.h"

#include <stdlib.h>
#include <string.h>

enum { COLS = RENDER_TIMER_COUNT + 1, WARMUP = 3 };

struct bench_result {
	uint32_t mode;
	bool taa;           /* the TAA pass ran (--taa, on by default in temporal and svgf) */
	uint32_t frames;
	double med[COLS], lo[COLS], hi[COLS]; /* per pass, then the whole frame */
	double rays_per_frame;
	double mrays_per_s; /* trace pass only */
	double fps;         /* from the median whole-frame GPU time */
};

static const char *const mode_names[] = {"raw", "temporal", "svgf"};

static int
cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

static int
bench_mode(struct cli *c, struct mem *m, struct gpu *g, const struct scene *s, uint32_t mode,
	   struct bench_result *out)
{
	arena_temp t = arena_temp_begin(&m->permanent);
	struct render_options o = c->render;
	o.mode = mode;
	o.time_end = (double)(c->frames + WARMUP + FRAME_LAG) * s->time_step; /* what the loop below reaches */
	struct renderer r;
	TRY(renderer_create(&r, g, m, s, &o));
	uint32_t n = c->frames;
	double *ms = arena_push(&m->permanent, double, (size_t)n * COLS);
	double ray_sum = 0;
	uint32_t got = 0;
	int st = 0;
	for (uint32_t f = 0; got < n && st == 0; f++) {
		st = renderer_frame(&r, f * s->time_step, f ? (f - 1) * s->time_step : 0);
		/* renderer_frame waited for the frame FRAME_LAG back: its timings */
		if (st != 0 || f < WARMUP + FRAME_LAG || !r.timing_ready)
			continue;
		double total = 0;
		for (uint32_t k = 0; k < RENDER_TIMER_COUNT; k++) {
			ms[(size_t)k * n + got] = r.last_ms[k];
			total += r.last_ms[k];
		}
		ms[(size_t)RENDER_TIMER_COUNT * n + got] = total;
		ray_sum += (double)r.last_rays;
		got++;
	}
	bool taa = r.taa.enabled;
	renderer_destroy(&r);
	if (st == 0) {
		memset(out, 0, sizeof(*out));
		out->mode = mode;
		out->taa = taa;
		out->frames = got;
		for (uint32_t k = 0; k < COLS; k++) {
			double *v = ms + (size_t)k * n;
			qsort(v, got, sizeof(double), cmp_double);
			out->med[k] = v[got / 2];
			out->lo[k] = v[0];
			out->hi[k] = v[got - 1];
		}
		out->rays_per_frame = ray_sum / got;
		out->mrays_per_s = out->rays_per_frame / (out->med[RENDER_TIMER_TRACE] * 1e-3) / 1e6;
		out->fps = 1000.0 / out->med[RENDER_TIMER_COUNT];
	}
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

static void
print_table(const struct bench_result *b)
{
	printf("\nmode %s: %u frames after %u warm-up\n", mode_names[b->mode], b->frames, (unsigned)WARMUP);
	printf("  %-11s %10s %10s %10s\n", "pass", "median ms", "min ms", "max ms");
	for (uint32_t k = 0; k < COLS; k++) {
		if (k < RENDER_TIMER_COUNT && !pass_runs(b, k))
			continue;
		printf("  %-11s %10.3f %10.3f %10.3f\n", k < RENDER_TIMER_COUNT ? renderer_timer_name(k) : "frame",
		       b->med[k], b->lo[k], b->hi[k]);
	}
	printf("  %.2f fps, %.0f rays/frame, %.3f Mrays/s in the trace pass\n", b->fps, b->rays_per_frame,
	       b->mrays_per_s);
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
		json_kv_double(&w, "fps", b[i].fps, "%.3f");
		json_kv_double(&w, "rays_per_frame", b[i].rays_per_frame, "%.0f");
		json_kv_double(&w, "mrays_per_s", b[i].mrays_per_s, "%.4f");
		json_end(&w);
	}
	json_finish(&w);
}

int
bench_run(struct cli *c, struct mem *m, struct gpu *g)
{
	struct scene s;
	TRY(scene_open(&m->permanent, c->scene, &s));
	struct bench_result res[3];
	uint32_t n = 0;
	if (cli_given(c, "--mode")) {
		TRY(bench_mode(c, m, g, &s, c->render.mode, &res[n++]));
	} else {
		for (uint32_t mode = SVGF_MODE_RAW; mode <= SVGF_MODE_SVGF; mode++)
			TRY(bench_mode(c, m, g, &s, mode, &res[n++]));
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
	/* the reference renderer's table */
	printf("\n  %-10s %10s %10s %12s\n", "mode", "fps", "frame ms", "vs raw");
	for (uint32_t i = n; i-- > 0;)
		printf("  %-10s %10.2f %10.3f %11.2fx\n", mode_names[res[i].mode], res[i].fps,
		       res[i].med[RENDER_TIMER_COUNT], res[i].fps / res[0].fps);
	return 0;
}
