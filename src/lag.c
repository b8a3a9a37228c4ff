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
/* the whole image, and without the directly seen emitters (what the filter and gradients act on) */
enum { LAG_ALL, LAG_LIT, LAG_METRICS };
static const char *const metric_label[LAG_METRICS] = {"whole image", "seen emitters masked"};
static const char *const metric_key[LAG_METRICS] = {"all", "lit"};

struct lag_metric {
	double *rmse;                /* per frame, mean over seeds */
	double *after_s, *last_s, *static_s; /* per seed */
	struct metrics_interval after;  /* RMSE from the change on (or after the warm-up) */
	struct metrics_interval last;   /* over the last LAG_STATIC_FRAMES frames */
	struct metrics_interval static_level; /* the still run's last LAG_STATIC_FRAMES, at the last frame's time */
	double before;               /* over the LAG_STATIC_FRAMES before the change: the scene still so far */
	int32_t lag;                 /* frames from the change until under the threshold; -1: never */
	double threshold;
};

struct lag_config {
	const char *label;
	bool gradients;
	struct lag_metric m[LAG_METRICS];
	double ms; /* GPU ms per frame, median */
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

/* The reference of frame f at ro's settings (spp samples) in DIR/NAME-F.pfm:
 * reused where its sidecar fits, else rendered; into img (w x h linear rgb). */
static int
cached_reference(struct cli *c, struct mem *m, struct gpu *g, const struct scene *s, const struct render_options *ro,
		 const char *name, uint32_t f, uint32_t spp, float **img, uint32_t *rendered)
{
	char path[OUTFILE_PATH_MAX];
	snprintf(path, sizeof(path), "%s/%s-%u.pfm", c->out, name, f);
	if (reference_fits(&m->permanent, path, c->lag, f, ro, spp)) {
		fprintf(stderr, "faust: accuracy --lag: reusing %s\n", path);
	} else {
		const struct reference_options rop = {c->lag, f, spp, path, false};
		fprintf(stderr, "faust: accuracy --lag: %s of frame %u (%u spp)\n", name, f, spp);
		TRY(reference_render(g, m, s, ro, &rop));
		(*rendered)++;
	}
	uint32_t w, h;
	TRY(image_read_pfm(&m->permanent, path, img, &w, &h));
	if (w != ro->width || h != ro->height)
		return err_fail(FAUST_EXIT_INPUT, "%s is %ux%u, the run %ux%u", path, w, h, ro->width, ro->height);
	return 0;
}

/* mask: 1 within LAG_EMITTER_PX of a pixel where emitters are seen
 * directly (emit: the primary hits' emission alone, box-filtered). */
static void
emitter_mask(uint8_t *mask, const float *emit, uint32_t w, uint32_t h)
{
	memset(mask, 0, (size_t)w * h);
	const int r = LAG_EMITTER_PX;
	for (uint32_t y = 0; y < h; y++)
		for (uint32_t x = 0; x < w; x++) {
			const float *e = &emit[((size_t)y * w + x) * 3];
			if (!(e[0] > 0 || e[1] > 0 || e[2] > 0))
				continue;
			for (int dy = -r; dy <= r; dy++)
				for (int dx = -r; dx <= r; dx++) {
					int64_t xx = (int64_t)x + dx, yy = (int64_t)y + dy;
					if (xx >= 0 && yy >= 0 && xx < w && yy < h)
						mask[(size_t)yy * w + (size_t)xx] = 1;
				}
		}
}

/* ref[f] and mask[f] for every frame: rendered where the state changed,
 * else the last one's. The references in DIR/lag-reference-F.pfm, the
 * directly seen emitters (no bounce) in DIR/lag-emitters-F.pfm. */
static int
references(struct cli *c, struct mem *m, struct gpu *g, const struct scene *s, const struct render_options *o,
	   uint32_t frames, float **ref, uint8_t **mask, uint32_t *rendered)
{
	size_t n = 16 * (size_t)s->instance_count + 3 * (size_t)s->material_count + 6;
	float *prev = arena_push(&m->permanent, float, n), *cur = arena_push(&m->permanent, float, n);
	struct render_options ro = *o;
	ro.nee = true;
	ro.pixel_filter = PIXEL_FILTER_BOX;
	ro.seed = o->seed ^ 0x9e3779b9u; /* samples independent of the runs' */
	struct render_options re = ro;
	re.bounces = 0; /* the primary hits' emission alone */
	*rendered = 0;
	for (uint32_t f = 0; f < frames; f++) {
		state_at(s, f * s->time_step, cur);
		if (f > 0 && memcmp(cur, prev, n * sizeof(float)) == 0) {
			ref[f] = ref[f - 1];
			mask[f] = mask[f - 1];
			continue;
		}
		memcpy(prev, cur, n * sizeof(float));
		TRY(cached_reference(c, m, g, s, &ro, "lag-reference", f, LAG_REF_SPP, &ref[f], rendered));
		metrics_tonemap(ref[f], ref[f], (size_t)o->width * o->height * 3); /* compared as the display shows it */
		mask[f] = arena_push(&m->permanent, uint8_t, (size_t)o->width * o->height);
		arena_temp t = arena_temp_begin(&m->permanent);
		float *emit;
		int st = cached_reference(c, m, g, s, &re, "lag-emitters", f, LAG_EMITTER_SPP, &emit, rendered);
		if (st == 0)
			emitter_mask(mask[f], emit, o->width, o->height);
		arena_temp_end(t);
		TRY(st);
	}
	return 0;
}

/* Tonemapped RMSE over the pixels mask leaves (all with mask NULL). */
static double
rmse_masked(const float *x, const float *y, const uint8_t *mask, size_t px)
{
	double sum = 0;
	size_t n = 0;
	for (size_t i = 0; i < px; i++) {
		if (mask && mask[i])
			continue;
		for (size_t k = 0; k < 3; k++) {
			double d = (double)x[i * 3 + k] - (double)y[i * 3 + k];
			sum += d * d;
		}
		n += 3;
	}
	return n ? sqrt(sum / (double)n) : NAN;
}

static int
cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* One run per seed (o->seed + sd, a camera cut between them): the
 * scene's frames through o, RMSE per seed and frame against ref into
 * out[metric][sd * frames + f]; still >= 0: every frame at that time
 * instead (no change at all; ref and mask are that time's). ms: the
 * median GPU ms per frame, or NULL. */
static int
run(struct mem *m, struct gpu *g, const struct scene *s, const struct render_options *o, uint32_t frames,
    uint32_t seeds, float *const *ref, uint8_t *const *mask, double still, double *out[LAG_METRICS], double *ms)
{
	size_t px = (size_t)o->width * o->height;
	arena_temp tmp = arena_temp_begin(&m->permanent);
	float *rgb = arena_push(&m->permanent, float, px * 3);
	double *t_ms = arena_push(&m->permanent, double, (size_t)frames * seeds);
	struct renderer r;
	int st = renderer_create(&r, g, m, s, o);
	if (st != 0) {
		arena_temp_end(tmp);
		return st;
	}
	uint32_t got = 0;
	for (uint32_t sd = 0; sd < seeds && st == 0; sd++) {
		if (sd > 0)
			renderer_restart(&r, o->seed + sd);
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
			uint32_t fr = still >= 0 ? 0 : f;
			out[LAG_ALL][(size_t)sd * frames + f] = rmse_masked(rgb, ref[fr], NULL, px);
			out[LAG_LIT][(size_t)sd * frames + f] = rmse_masked(rgb, ref[fr], mask[fr], px);
			double total = 0;
			for (uint32_t i = 0; i < RENDER_TIMER_COUNT; i++)
				total += r.last_ms[i];
			if (f >= ACCURACY_WARMUP && r.timing_ready)
				t_ms[got++] = total;
		}
	}
	renderer_destroy(&r);
	if (st == 0 && ms) {
		qsort(t_ms, got, sizeof(double), cmp_double);
		*ms = got ? t_ms[got / 2] : NAN;
	}
	arena_temp_end(tmp);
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

/* Metric x's figures from the per-seed runs (run's out, still: the still runs'). */
static void
summarise(arena *a, struct lag_metric *x, const double *out, const double *still, uint32_t frames, uint32_t seeds,
	  uint32_t change)
{
	x->rmse = arena_push(a, double, frames);
	x->after_s = arena_push(a, double, seeds);
	x->last_s = arena_push(a, double, seeds);
	x->static_s = arena_push(a, double, seeds);
	uint32_t from = change ? change : frames > LAG_WARMUP ? LAG_WARMUP : 0;
	uint32_t tail = frames > LAG_STATIC_FRAMES ? frames - LAG_STATIC_FRAMES : 0;
	for (uint32_t f = 0; f < frames; f++) {
		x->rmse[f] = 0;
		for (uint32_t sd = 0; sd < seeds; sd++)
			x->rmse[f] += out[(size_t)sd * frames + f] / seeds;
	}
	for (uint32_t sd = 0; sd < seeds; sd++) {
		x->after_s[sd] = mean(out + (size_t)sd * frames, from, frames);
		x->last_s[sd] = mean(out + (size_t)sd * frames, tail, frames);
		x->static_s[sd] = mean(still + (size_t)sd * LAG_STILL_FRAMES, LAG_STILL_FRAMES - LAG_STATIC_FRAMES,
				       LAG_STILL_FRAMES);
	}
	metrics_interval(x->after_s, seeds, &x->after);
	metrics_interval(x->last_s, seeds, &x->last);
	metrics_interval(x->static_s, seeds, &x->static_level);
	x->before = mean(x->rmse, change > LAG_STATIC_FRAMES ? change - LAG_STATIC_FRAMES : 0, change);
	x->lag = -1;
	x->threshold = NAN;
}

/* Metric i's threshold and lags: LAG_SLACK x plain svgf's static level
 * after the change plus LAG_FLOOR of the change's size (a light switched
 * off leaves a black room, whose static level is 0). */
static void
lags(struct lag_config *k, uint32_t i, uint32_t frames, uint32_t change, double size)
{
	if (change == 0)
		return;
	double threshold = LAG_SLACK * k[LAG_PLAIN].m[i].static_level.mean + LAG_FLOOR * size;
	for (uint32_t c = 0; c < LAG_CONFIGS; c++) {
		/* the first frame from which on every frame is under the threshold */
		struct lag_metric *x = &k[c].m[i];
		uint32_t f = frames;
		while (f > change && x->rmse[f - 1] <= threshold)
			f--;
		x->lag = f < frames ? (int32_t)(f - change + 1) : -1;
		x->threshold = threshold;
	}
}

static int
write_csv(const char *dir, const struct lag_config *k, uint32_t frames)
{
	struct outfile of;
	TRY(outfile_open_in(&of, dir, "lag.csv"));
	fprintf(of.fp, "frame,rmse_svgf,rmse_svgf_gradients,rmse_lit_svgf,rmse_lit_svgf_gradients\n");
	for (uint32_t f = 0; f < frames; f++)
		fprintf(of.fp, "%u,%.6g,%.6g,%.6g,%.6g\n", f, k[LAG_PLAIN].m[LAG_ALL].rmse[f],
			k[LAG_GRADIENTS].m[LAG_ALL].rmse[f], k[LAG_PLAIN].m[LAG_LIT].rmse[f],
			k[LAG_GRADIENTS].m[LAG_LIT].rmse[f]);
	return outfile_commit(&of);
}

static void
json_interval(struct json_writer *w, const char *key, const struct metrics_interval *x)
{
	json_key(w, key);
	json_object(w, 0);
	json_kv_double(w, "mean", x->mean, "%.6g");
	json_kv_double(w, "half", x->half, "%.6g");
	json_end(w);
}

static int
write_json(const char *dir, const struct cli *c, const struct gpu *g, const struct render_options *o,
	   const struct lag_config *k, uint32_t frames, uint32_t seeds, uint32_t change, const double *size,
	   const struct metrics_interval *ratio, const char *date)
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
	json_kv_uint(&w, "seeds", seeds);
	json_kv_uint(&w, "change", change);
	json_kv_uint(&w, "reference_spp", LAG_REF_SPP);
	json_kv_string(&w, "device", g->props.deviceName);
	json_kv_string(&w, "date", date);
	json_key(&w, "rmse_ratio_plain_over_gradients");
	json_object(&w, 0);
	for (uint32_t i = 0; i < LAG_METRICS; i++)
		json_interval(&w, metric_key[i], &ratio[i]);
	json_end(&w);
	json_key(&w, "configs");
	json_array(&w, JSON_LINES);
	for (uint32_t i = 0; i < LAG_CONFIGS; i++) {
		json_object(&w, 0);
		json_kv_string(&w, "label", k[i].label);
		json_kv_bool(&w, "temporal_gradients", k[i].gradients);
		json_kv_double(&w, "gpu_ms", k[i].ms, "%.6g");
		for (uint32_t j = 0; j < LAG_METRICS; j++) {
			const struct lag_metric *x = &k[i].m[j];
			json_key(&w, metric_key[j]);
			json_object(&w, 0);
			json_interval(&w, change ? "rmse_from_change" : "rmse_after_warmup", &x->after);
			json_interval(&w, "rmse_last_frames", &x->last);
			json_interval(&w, "static_rmse", &x->static_level);
			if (change) {
				json_kv_double(&w, "threshold", x->threshold, "%.6g");
				json_kv_double(&w, "change_rmse", size[j], "%.6g");
				json_kv_double(&w, "rmse_before_change", x->before, "%.6g");
				json_key(&w, "lag_frames");
				if (x->lag >= 0)
					json_int(&w, x->lag);
				else
					json_null(&w);
			}
			json_key(&w, "rmse_per_frame");
			json_array(&w, 0);
			for (uint32_t f = 0; f < frames; f++)
				json_double(&w, x->rmse[f], "%.6g");
			json_end(&w);
			json_end(&w);
		}
		json_end(&w);
	}
	json_end(&w);
	json_finish(&w);
	return outfile_commit(&of);
}

/* "mean +- half" (or the mean alone with one seed) */
static const char *
pm(char *buf, size_t n, const struct metrics_interval *x)
{
	if (isnan(x->half))
		snprintf(buf, n, "%.4g", x->mean);
	else if (fabs(x->mean) >= 1000) /* a ratio to an error of 0 */
		snprintf(buf, n, "%.4g +- %.4g", x->mean, x->half);
	else
		snprintf(buf, n, "%.4f +- %.4f", x->mean, x->half);
	return buf;
}

static int
write_md(const char *dir, const struct cli *c, const struct gpu *g, const struct render_options *o,
	 const struct lag_config *k, uint32_t frames, uint32_t seeds, uint32_t change, const double *size,
	 const struct metrics_interval *ratio, const char *date)
{
	struct outfile of;
	TRY(outfile_open_in(&of, dir, "lag.md"));
	FILE *f = of.fp;
	fprintf(f,
		"Lag: %s, %ux%u, %u spp, %u bounces, NEE %s, %u frames, %u seeds (means +- 95%% intervals); "
		"per-frame references of %u spp; %s, %s\n\n",
		c->lag, o->width, o->height, o->spp, o->bounces, o->nee ? "on" : "off", frames, seeds, LAG_REF_SPP,
		g->props.deviceName, date);
	uint32_t tail = frames > LAG_STATIC_FRAMES ? frames - LAG_STATIC_FRAMES : 0;
	if (change) {
		for (uint32_t j = 0; j < LAG_METRICS; j++)
			fprintf(f, "%s: change at frame %u of RMSE %.4g between the references before and after it; "
				   "threshold %.4g (%.2f x plain svgf's static RMSE + %.2f x the change)\n\n",
				metric_label[j], change, size[j], k[LAG_PLAIN].m[j].threshold, LAG_SLACK, LAG_FLOOR);
		fprintf(f,
			"| configuration | pixels | lag (frames) | RMSE frames %u-%u (still) | static RMSE after the change | "
			"mean RMSE from frame %u | GPU ms/frame |\n",
			change > LAG_STATIC_FRAMES ? change - LAG_STATIC_FRAMES : 0, change - 1, change);
		fprintf(f, "| --- | --- | ---: | ---: | ---: | ---: | ---: |\n");
	} else {
		fprintf(f,
			"| configuration | pixels | mean RMSE after frame %d | RMSE frames %u-%u | still at frame %u's "
			"time (no lag) | GPU ms/frame |\n",
			LAG_WARMUP, tail, frames - 1, frames - 1);
		fprintf(f, "| --- | --- | ---: | ---: | ---: | ---: |\n");
	}
	for (uint32_t i = 0; i < LAG_CONFIGS; i++)
		for (uint32_t j = 0; j < LAG_METRICS; j++) {
			const struct lag_metric *x = &k[i].m[j];
			char a[48], b[48], d[48], lag[16];
			snprintf(lag, sizeof(lag), x->lag >= 0 ? "%d" : "> %d", x->lag >= 0 ? x->lag : (int)(frames - change));
			if (change)
				fprintf(f, "| %s | %s | %s | %.4f | %s | %s | %.2f |\n", k[i].label, metric_label[j], lag,
					x->before, pm(a, sizeof(a), &x->static_level), pm(b, sizeof(b), &x->after),
					k[i].ms);
			else
				fprintf(f, "| %s | %s | %s | %s | %s | %.2f |\n", k[i].label, metric_label[j],
					pm(a, sizeof(a), &x->after), pm(b, sizeof(b), &x->last),
					pm(d, sizeof(d), &x->static_level), k[i].ms);
		}
	fprintf(f, "\nRMSE ratio plain / gradients (%s, per seed):", change ? "from the change" : "after the warm-up");
	for (uint32_t j = 0; j < LAG_METRICS; j++) {
		char a[48];
		fprintf(f, "%s %s %s", j ? ";" : "", metric_label[j], pm(a, sizeof(a), &ratio[j]));
	}
	fprintf(f, "; GPU time ratio gradients / plain: %.3f (one process, not interleaved: faust bench for the cost)\n",
		k[LAG_GRADIENTS].ms / k[LAG_PLAIN].ms);
	return outfile_commit(&of);
}

int
lag_run(struct cli *c, struct mem *m, struct gpu *g)
{
	uint32_t frames = c->frames ? c->frames : LAG_DEFAULT_FRAMES;
	uint32_t change = c->lag_change;
	uint32_t seeds = c->acc_seeds;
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
	uint8_t **mask = arena_push(&m->permanent, uint8_t *, frames);
	uint32_t rendered;
	TRY(references(c, m, g, &s, &o, frames, ref, mask, &rendered));
	struct lag_config k[LAG_CONFIGS] = {{"svgf", false}, {"svgf + temporal gradients", true}};
	double *out[LAG_METRICS], *still[LAG_METRICS];
	for (uint32_t j = 0; j < LAG_METRICS; j++) {
		out[j] = arena_push(&m->permanent, double, (size_t)frames * seeds);
		still[j] = arena_push(&m->permanent, double, (size_t)LAG_STILL_FRAMES * seeds);
	}
	for (uint32_t i = 0; i < LAG_CONFIGS; i++) {
		o.temporal_gradients = k[i].gradients;
		int st = run(m, g, &s, &o, frames, seeds, ref, mask, -1.0, out, &k[i].ms);
		/* the still runs: the last frame's lighting from the start, the static level */
		if (st == 0)
			st = run(m, g, &s, &o, LAG_STILL_FRAMES, seeds, &ref[frames - 1], &mask[frames - 1],
				 (frames - 1) * s.time_step, still, NULL);
		if (st == FAUST_EXIT_STOPPED)
			fprintf(stderr, "faust: accuracy --lag: stopped by %s; no table written\n", sig_name(sig_stop()));
		TRY(st);
		for (uint32_t j = 0; j < LAG_METRICS; j++)
			summarise(&m->permanent, &k[i].m[j], out[j], still[j], frames, seeds, change);
	}
	/* the change's size: what a filter that never let go would be off by
	 * (lit: masked where emitters are seen before or after it) */
	double size[LAG_METRICS] = {0, 0};
	struct metrics_interval ratio[LAG_METRICS];
	size_t px = (size_t)o.width * o.height;
	uint8_t *both = arena_push(&m->permanent, uint8_t, px);
	for (size_t i = 0; i < px; i++)
		both[i] = mask[change ? change - 1 : 0][i] | mask[frames - 1][i];
	double *r = arena_push(&m->permanent, double, seeds);
	for (uint32_t j = 0; j < LAG_METRICS; j++) {
		if (change)
			size[j] = rmse_masked(ref[change - 1], ref[frames - 1], j == LAG_LIT ? both : NULL, px);
		lags(k, j, frames, change, size[j]);
		for (uint32_t sd = 0; sd < seeds; sd++)
			r[sd] = k[LAG_PLAIN].m[j].after_s[sd] / k[LAG_GRADIENTS].m[j].after_s[sd];
		metrics_interval(r, seeds, &ratio[j]);
	}
	for (uint32_t i = 0; i < LAG_CONFIGS; i++)
		for (uint32_t j = 0; j < LAG_METRICS; j++)
			fprintf(stderr, "faust: accuracy --lag %-26s %-21s lag %3d frames  RMSE %.4g  %.2f ms\n", k[i].label,
				metric_label[j], k[i].m[j].lag, k[i].m[j].after.mean, k[i].ms);
	char date[32];
	time_t now = time(NULL);
	struct tm tm;
	gmtime_r(&now, &tm);
	strftime(date, sizeof(date), "%Y-%m-%dT%H:%M:%SZ", &tm);
	TRY(write_csv(c->out, k, frames));
	TRY(write_json(c->out, c, g, &o, k, frames, seeds, change, size, ratio, date));
	TRY(write_md(c->out, c, g, &o, k, frames, seeds, change, size, ratio, date));
	fprintf(stderr, "faust: accuracy --lag: %u references rendered; %s/lag.{md,json,csv}\n", rendered, c->out);
	return 0;
}
