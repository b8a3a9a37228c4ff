/* lag.c: faust accuracy --lag (see lag.h). */
#include "lag.h"

#include "accuracy.h"
#include "err.h"
#include "image.h"
#include "json.h"
#include "metrics.h"
#include "outfile.h"
#include "reference.h"
#include "sig.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

enum { LAG_PLAIN, LAG_GRADIENTS, LAG_CONFIGS };

struct lag_config {
	const char *label;
	bool gradients;
	double *rmse;       /* per frame */
	double ms;          /* GPU ms per frame, median */
	double static_level; /* mean RMSE over the last LAG_STATIC_FRAMES of a still run at the last frame's time */
	double after;       /* mean RMSE from the change on (or after the warm-up) */
	double before;      /* mean RMSE over the LAG_STATIC_FRAMES before the change: the scene still so far */
	int32_t lag;        /* frames from the change until under the threshold; -1: never */
};

/* The first value of an accuracy list ("1,4" -> 1), def without one. */
static double
first_of(const char *list, double def)
{
	if (!list || !*list)
		return def;
	return strtod(list, NULL);
}

/* What frame time t shows of s, as floats: every instance's matrix, every
 * material's emission, the camera's position and target. */
static void
state_at(const struct scene *s, double t, float *out)
{
	for (uint32_t i = 0; i < s->instance_count; i++)
		scene_instance_matrix(&s->instances[i], t, out + 16 * i);
	out += 16 * s->instance_count;
	for (uint32_t i = 0; i < s->material_count; i++)
		scene_material_emission(&s->materials[i], t, out + 3 * i);
	out += 3 * s->material_count;
	scene_camera_at(&s->camera, t, out, out + 3);
}

/* ref[f] for every frame: rendered where the state changed, else the last one's. */
static int
references(struct cli *c, struct mem *m, struct gpu *g, const struct scene *s, const struct render_options *o,
	   uint32_t frames, float **ref, uint32_t *rendered)
{
	size_t n = 16 * (size_t)s->instance_count + 3 * (size_t)s->material_count + 6;
	float *prev = arena_push(&m->permanent, float, n), *cur = arena_push(&m->permanent, float, n);
	char path[OUTFILE_PATH_MAX];
	snprintf(path, sizeof(path), "%s/lag-reference.pfm", c->out);
	*rendered = 0;
	for (uint32_t f = 0; f < frames; f++) {
		state_at(s, f * s->time_step, cur);
		if (f > 0 && memcmp(cur, prev, n * sizeof(float)) == 0) {
			ref[f] = ref[f - 1];
			continue;
		}
		memcpy(prev, cur, n * sizeof(float));
		struct render_options ro = *o;
		ro.nee = true;
		ro.pixel_filter = PIXEL_FILTER_BOX;
		ro.seed = o->seed ^ 0x9e3779b9u; /* samples independent of the runs' */
		const struct reference_options rop = {c->lag, f, LAG_REF_SPP, path, false};
		fprintf(stderr, "faust: accuracy --lag: reference of frame %u (%u spp)\n", f, LAG_REF_SPP);
		TRY(reference_render(g, m, s, &ro, &rop));
		uint32_t w, h;
		TRY(image_read_pfm(&m->permanent, path, &ref[f], &w, &h));
		metrics_tonemap(ref[f], ref[f], (size_t)w * h * 3); /* compared as the display shows it */
		(*rendered)++;
	}
	return 0;
}

static int
cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* One run: the scene's frames through o, RMSE per frame against ref into
 * rmse; still >= 0: every frame at that time instead (no change at all). */
static int
run(struct mem *m, struct gpu *g, const struct scene *s, const struct render_options *o, uint32_t frames,
    float *const *ref, double still, double *rmse, struct lag_config *k)
{
	size_t px = (size_t)o->width * o->height;
	float *rgb = arena_push(&m->permanent, float, px * 3);
	double *ms = arena_push(&m->permanent, double, frames);
	struct renderer r;
	TRY(renderer_create(&r, g, m, s, o));
	int st = 0;
	uint32_t got = 0;
	for (uint32_t f = 0; f < frames && st == 0; f++) {
		double t = still >= 0 ? still : f * s->time_step;
		st = renderer_frame(&r, t, f && still < 0 ? t - s->time_step : t);
		const float *hdr;
		if (st == 0)
			st = renderer_read(&r, NULL, &hdr);
		if (st != 0)
			break;
		for (size_t i = 0; i < px; i++)
			memcpy(&rgb[i * 3], &hdr[i * 4], sizeof(float) * 3);
		metrics_tonemap(rgb, rgb, px * 3);
		rmse[f] = metrics_rmse(rgb, still >= 0 ? ref[0] : ref[f], o->width, o->height);
		double total = 0;
		for (uint32_t i = 0; i < RENDER_TIMER_COUNT; i++)
			total += r.last_ms[i];
		if (f >= ACCURACY_WARMUP && r.timing_ready)
			ms[got++] = total;
	}
	renderer_destroy(&r);
	if (st == 0 && still < 0) {
		qsort(ms, got, sizeof(double), cmp_double);
		k->ms = got ? ms[got / 2] : NAN;
	}
	return st;
}

static double
mean(const double *v, uint32_t from, uint32_t to)
{
	double s = 0;
	for (uint32_t i = from; i < to; i++)
		s += v[i];
	return to > from ? s / (to - from) : NAN;
}

/* The threshold and each lag: LAG_SLACK x plain svgf's static level after
 * the change plus LAG_FLOOR of the change's size (a light switched off
 * leaves a black room, whose static level is 0). */
static double
lags(struct lag_config *k, uint32_t frames, uint32_t change, double size)
{
	for (uint32_t i = 0; i < LAG_CONFIGS; i++) {
		k[i].after = mean(k[i].rmse, change ? change : frames > LAG_WARMUP ? LAG_WARMUP : 0, frames);
		k[i].before = mean(k[i].rmse, change > LAG_STATIC_FRAMES ? change - LAG_STATIC_FRAMES : 0, change);
		k[i].lag = -1;
	}
	if (change == 0)
		return NAN;
	double threshold = LAG_SLACK * k[LAG_PLAIN].static_level + LAG_FLOOR * size;
	for (uint32_t i = 0; i < LAG_CONFIGS; i++) {
		/* the first frame from which on every frame is under the threshold */
		uint32_t f = frames;
		while (f > change && k[i].rmse[f - 1] <= threshold)
			f--;
		k[i].lag = f < frames ? (int32_t)(f - change + 1) : -1;
	}
	return threshold;
}

static int
write_csv(const char *dir, const struct lag_config *k, uint32_t frames)
{
	struct outfile of;
	TRY(outfile_open_in(&of, dir, "lag.csv"));
	fprintf(of.fp, "frame,rmse_svgf,rmse_svgf_gradients\n");
	for (uint32_t f = 0; f < frames; f++)
		fprintf(of.fp, "%u,%.6g,%.6g\n", f, k[LAG_PLAIN].rmse[f], k[LAG_GRADIENTS].rmse[f]);
	return outfile_commit(&of);
}

static int
write_json(const char *dir, const struct cli *c, const struct gpu *g, const struct render_options *o,
	   const struct lag_config *k, uint32_t frames, uint32_t change, double threshold, double size, const char *date)
{
	struct outfile of;
	TRY(outfile_open_in(&of, dir, "lag.json"));
	struct json_writer w;
	json_init(&w, of.fp);
	json_object(&w, 0);
	json_kv_string(&w, "scene", c->lag);
	json_kv_uint(&w, "width", o->width);
	json_kv_uint(&w, "height", o->height);
	json_kv_uint(&w, "spp", o->spp);
	json_kv_uint(&w, "bounces", o->bounces);
	json_kv_bool(&w, "nee", o->nee);
	json_kv_uint(&w, "frames", frames);
	json_kv_uint(&w, "change", change);
	json_kv_uint(&w, "reference_spp", LAG_REF_SPP);
	json_kv_double(&w, "threshold", threshold, "%.6g");
	json_kv_double(&w, "change_rmse", size, "%.6g");
	json_kv_string(&w, "device", g->props.deviceName);
	json_kv_string(&w, "date", date);
	json_key(&w, "configs");
	json_array(&w, JSON_LINES);
	for (uint32_t i = 0; i < LAG_CONFIGS; i++) {
		json_object(&w, 0);
		json_kv_string(&w, "label", k[i].label);
		json_kv_bool(&w, "temporal_gradients", k[i].gradients);
		json_kv_double(&w, "gpu_ms", k[i].ms, "%.6g");
		json_kv_double(&w, change ? "rmse_from_change" : "rmse_after_warmup", k[i].after, "%.6g");
		if (change) {
			json_kv_double(&w, "static_rmse", k[i].static_level, "%.6g");
			json_kv_double(&w, "rmse_before_change", k[i].before, "%.6g");
			json_key(&w, "lag_frames");
			if (k[i].lag >= 0)
				json_int(&w, k[i].lag);
			else
				json_null(&w);
		}
		json_key(&w, "rmse_per_frame");
		json_array(&w, 0);
		for (uint32_t f = 0; f < frames; f++)
			json_double(&w, k[i].rmse[f], "%.6g");
		json_end(&w);
		json_end(&w);
	}
	json_end(&w);
	json_finish(&w);
	return outfile_commit(&of);
}

static int
write_md(const char *dir, const struct cli *c, const struct gpu *g, const struct render_options *o,
	 const struct lag_config *k, uint32_t frames, uint32_t change, double threshold, double size, const char *date)
{
	struct outfile of;
	TRY(outfile_open_in(&of, dir, "lag.md"));
	FILE *f = of.fp;
	fprintf(f, "Lag: %s, %ux%u, %u spp, %u bounces, NEE %s, %u frames; per-frame references of %u spp; %s, %s\n\n",
		c->lag, o->width, o->height, o->spp, o->bounces, o->nee ? "on" : "off", frames, LAG_REF_SPP,
		g->props.deviceName, date);
	if (change) {
		fprintf(f,
			"Change at frame %u, of RMSE %.4g between the references before and after it; threshold %.4g "
			"(%.2f x plain svgf's static RMSE + %.2f x the change)\n\n",
			change, size, threshold, LAG_SLACK, LAG_FLOOR);
		fprintf(f,
			"| configuration | lag (frames) | RMSE frames %u-%u (still) | static RMSE after the change | "
			"mean RMSE from frame %u | GPU ms/frame |\n",
			change > LAG_STATIC_FRAMES ? change - LAG_STATIC_FRAMES : 0, change - 1, change);
		fprintf(f, "| --- | ---: | ---: | ---: | ---: | ---: |\n");
	} else {
		fprintf(f, "| configuration | mean RMSE after frame %d | GPU ms/frame |\n", LAG_WARMUP);
		fprintf(f, "| --- | ---: | ---: |\n");
	}
	for (uint32_t i = 0; i < LAG_CONFIGS; i++) {
		char lag[16];
		snprintf(lag, sizeof(lag), k[i].lag >= 0 ? "%d" : "> %d", k[i].lag >= 0 ? k[i].lag : (int)(frames - change));
		if (change)
			fprintf(f, "| %s | %s | %.4g | %.4g | %.4g | %.2f |\n", k[i].label, lag, k[i].before,
				k[i].static_level, k[i].after, k[i].ms);
		else
			fprintf(f, "| %s | %.4g | %.2f |\n", k[i].label, k[i].after, k[i].ms);
	}
	fprintf(f, "\nRMSE ratio plain / gradients: %.2f; time ratio gradients / plain: %.3f\n",
		k[LAG_PLAIN].after / k[LAG_GRADIENTS].after, k[LAG_GRADIENTS].ms / k[LAG_PLAIN].ms);
	return outfile_commit(&of);
}

int
lag_run(struct cli *c, struct mem *m, struct gpu *g)
{
	uint32_t frames = c->frames ? c->frames : LAG_DEFAULT_FRAMES;
	uint32_t change = c->lag_change;
	if (change >= frames)
		return err_fail(FAUST_EXIT_USAGE, "--lag-change %u: the run has %u frames (--frames)", change, frames);
	struct render_options o = c->render;
	o.mode = SVGF_MODE_SVGF;
	o.spp = (uint32_t)first_of(c->acc_spp, 1);
	o.bounces = (uint32_t)first_of(c->acc_bounces, 4);
	o.nee = first_of(c->acc_nee, 0) != 0;
	o.iterations = (uint32_t)first_of(c->acc_iterations, 5);
	o.history_tap = (uint32_t)first_of(c->acc_history_tap, 1);
	o.color_alpha = o.moments_alpha = (float)first_of(c->acc_color_alpha, 0.2);
	o.taa = c->acc_taa && strncmp(c->acc_taa, "off", 3) == 0 ? TAA_OFF : TAA_ON;
	o.accumulate = false;
	if (o.spp < 1 || o.history_tap > o.iterations || o.iterations > SV_MAX_ITERATIONS)
		return err_fail(FAUST_EXIT_USAGE, "--lag: --spp %u, --iterations %u, --history-tap %u: not a filter setting",
				o.spp, o.iterations, o.history_tap);
	struct scene s;
	TRY(scene_open(&m->permanent, c->lag, &s));
	o.time_end = (frames - 1) * s.time_step;
	if (mkdir(c->out, 0755) != 0 && errno != EEXIST)
		return err_fail(FAUST_EXIT_IO, "%s: %s", c->out, strerror(errno));
	float **ref = arena_push(&m->permanent, float *, frames);
	uint32_t rendered;
	TRY(references(c, m, g, &s, &o, frames, ref, &rendered));
	struct lag_config k[LAG_CONFIGS] = {{"svgf", false}, {"svgf + temporal gradients", true}};
	/* the still runs: the last frame's lighting from the start, the static level */
	double *still = arena_push(&m->permanent, double, LAG_STILL_FRAMES);
	for (uint32_t i = 0; i < LAG_CONFIGS; i++) {
		o.temporal_gradients = k[i].gradients;
		k[i].rmse = arena_push(&m->permanent, double, frames);
		int st = run(m, g, &s, &o, frames, ref, -1.0, k[i].rmse, &k[i]);
		if (st == 0 && change)
			st = run(m, g, &s, &o, LAG_STILL_FRAMES, &ref[frames - 1], (frames - 1) * s.time_step, still, &k[i]);
		if (st == FAUST_EXIT_STOPPED)
			fprintf(stderr, "faust: accuracy --lag: stopped by %s; no table written\n", sig_name(sig_stop()));
		TRY(st);
		k[i].static_level = mean(still, LAG_STILL_FRAMES - LAG_STATIC_FRAMES, LAG_STILL_FRAMES);
	}
	/* the change's size: what a filter that never let go would be off by */
	double size = change ? metrics_rmse(ref[change - 1], ref[frames - 1], o.width, o.height) : 0;
	double threshold = lags(k, frames, change, size);
	for (uint32_t i = 0; i < LAG_CONFIGS; i++)
		fprintf(stderr, "faust: accuracy --lag %-26s lag %3d frames  RMSE %.4g  %.2f ms\n", k[i].label, k[i].lag,
			k[i].after, k[i].ms);
	char date[32];
	time_t now = time(NULL);
	struct tm tm;
	gmtime_r(&now, &tm);
	strftime(date, sizeof(date), "%Y-%m-%dT%H:%M:%SZ", &tm);
	TRY(write_csv(c->out, k, frames));
	TRY(write_json(c->out, c, g, &o, k, frames, change, threshold, size, date));
	TRY(write_md(c->out, c, g, &o, k, frames, change, threshold, size, date));
	fprintf(stderr, "faust: accuracy --lag: %u references; %s/lag.{md,json,csv}\n", rendered, c->out);
	return 0;
}
