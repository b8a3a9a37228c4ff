/* accuracy.c: faust accuracy (see accuracy.h). */
#include "accuracy.h"

#include "err.h"
#include "json.h"
#include "outfile.h"
#include "sig.h"
#include "image.h"
#include "lag.h"
#include "metrics.h"
#include "reference.h"
#include "svgf.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define LIST_MAX 16

struct list {
	uint32_t n;
	double v[LIST_MAX];
};

struct config {
	uint32_t mode, spp, bounces, nee, iterations, history_tap, split;
	uint32_t filter, taa; /* PIXEL_FILTER_*, enum taa_setting (the grid: on or off) */
	float color_alpha;
	char label[64];
	double ms, rmse, relmse, ssim;
	double *rmse_frame; /* frames */
	bool pareto;
};

static const char *const mode_names[] = {"raw", "temporal", "svgf", NULL};

/* "1,4,16", or with names (NULL-terminated) "raw,svgf" as indices, into l;
 * def when s is NULL. */
static int
parse_list(const char *opt, const char *s, const char *def, const char *const *names, double lo, double hi,
	   struct list *l)
{
	l->n = 0;
	const char *p = s ? s : def;
	while (*p) {
		const char *e = strchr(p, ',');
		size_t len = e ? (size_t)(e - p) : strlen(p);
		char buf[32];
		if (len == 0 || len >= sizeof(buf) || l->n == LIST_MAX)
			return err_fail(FAUST_EXIT_USAGE, "%s %s: a comma list of at most %d values", opt, p, LIST_MAX);
		memcpy(buf, p, len);
		buf[len] = '\0';
		double v = -1;
		if (names) {
			for (uint32_t i = 0; names[i]; i++)
				if (strcmp(buf, names[i]) == 0)
					v = i;
		} else {
			char *end;
			v = strtod(buf, &end);
			if (*end)
				v = -1;
		}
		if (!(v >= lo && v <= hi)) {
			char want[64] = "in range";
			for (uint32_t i = 0; names && names[i]; i++)
				if (i >= lo && i <= hi)
					snprintf(want + (i > lo ? strlen(want) : 0), sizeof(want) - (i > lo ? strlen(want) : 0),
						 "%s%s", i > lo ? ", " : "one of ", names[i]);
			return err_fail(FAUST_EXIT_USAGE, "%s: '%s' is not %s", opt, buf, want);
		}
		l->v[l->n++] = v;
		p = e ? e + 1 : p + len;
	}
	if (l->n == 0)
		return err_fail(FAUST_EXIT_USAGE, "%s: empty list", opt);
	return 0;
}

static int
cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

static void
rgba_to_rgb(const float *rgba, float *rgb, size_t pixels)
{
	for (size_t i = 0; i < pixels; i++)
		for (int c = 0; c < 3; c++)
			rgb[i * 3 + (size_t)c] = rgba[i * 4 + (size_t)c];
}

static int
run_config(struct mem *m, struct gpu *g, const struct scene *s, const struct render_options *base,
	   uint32_t frames, const float *ref, struct config *k)
{
	struct render_options o = *base;
	o.mode = k->mode;
	o.spp = k->spp;
	o.bounces = k->bounces;
	o.nee = k->nee != 0;
	o.iterations = k->iterations;
	o.history_tap = k->history_tap;
	o.color_alpha = k->color_alpha;
	o.split_lighting = k->split != 0;
	o.pixel_filter = k->filter;
	o.taa = k->taa;
	o.accumulate = false;
	size_t px = (size_t)o.width * o.height;
	k->rmse_frame = arena_push(&m->permanent, double, frames);
	float *rgb = arena_push(&m->permanent, float, px * 3);
	arena_temp t = arena_temp_begin(&m->permanent);
	double *ms = arena_push(&m->permanent, double, frames);
	struct renderer r;
	TRY(renderer_create(&r, g, m, s, &o));
	int st = 0;
	uint32_t got = 0;
	for (uint32_t f = 0; f < frames && st == 0; f++) {
		st = renderer_frame(&r, 0.0, 0.0);
		const float *hdr;
		if (st == 0)
			st = renderer_read(&r, NULL, &hdr);
		if (st != 0)
			break;
		rgba_to_rgb(hdr, rgb, px);
		k->rmse_frame[f] = metrics_rmse(rgb, ref, o.width, o.height);
		/* renderer_read waited for this frame: its timestamps */
		double total = 0;
		for (uint32_t i = 0; i < RENDER_TIMER_COUNT; i++)
			total += r.last_ms[i];
		uint32_t warm = frames > ACCURACY_WARMUP ? ACCURACY_WARMUP : 0;
		if (f >= warm && r.timing_ready)
			ms[got++] = total;
	}
	if (st == 0) {
		qsort(ms, got, sizeof(double), cmp_double);
		k->ms = got ? ms[got / 2] : NAN;
		k->rmse = metrics_rmse(rgb, ref, o.width, o.height);
		k->relmse = metrics_relmse(rgb, ref, o.width, o.height);
		k->ssim = metrics_ssim(&m->frame, rgb, ref, o.width, o.height, 1.0);
	}
	renderer_destroy(&r);
	arena_temp_end(t);
	return st;
}

/* >>reference: --ref, or DIR/reference.pfm cached, or rendered now */
/* Whether pfm's JSON sidecar says it is the reference this sweep needs:
 * the same scene, frame 0, the sweep's size, at least its bounces and the
 * default spp. A sidecar that is not strict JSON is reported and ignored. */
static bool
sidecar_matches(arena *a, const char *pfm, const char *scene_name, const struct render_options *o,
		uint32_t bounces)
{
	char path[OUTFILE_PATH_MAX + 8];
	snprintf(path, sizeof(path), "%s.json", pfm);
	FILE *f = fopen(path, "rb");
	if (!f)
		return false;
	enum { SIDECAR_MAX = 64 << 10 };
	arena_temp t = arena_temp_begin(a);
	char *text = arena_push(a, char, SIDECAR_MAX);
	size_t n = fread(text, 1, SIDECAR_MAX, f);
	fclose(f);
	struct json_value *v;
	const char *scene = NULL;
	double frame = -1, w = 0, h = 0, b = 0, spp = 0;
	bool ok = n < SIDECAR_MAX && json_parse(a, path, text, n, &v) == 0;
	const char *filter = NULL;
	ok = ok && json_get_string(v, "scene", &scene) && json_get_number(v, "frame", &frame) &&
	     json_get_number(v, "width", &w) && json_get_number(v, "height", &h) &&
	     json_get_number(v, "bounces", &b) && json_get_number(v, "spp", &spp);
	/* box-filtered: a reference from before the pixel filter has none (centres) */
	ok = ok && json_get_string(v, "pixel_filter", &filter) && strcmp(filter, "box") == 0;
	bool match = ok && strcmp(scene, scene_name) == 0 && frame == 0 && w == o->width && h == o->height &&
		     b >= bounces && spp >= REFERENCE_DEFAULT_SPP;
	if (!match)
		fprintf(stderr, "faust: accuracy: %s is not the reference for %s at %ux%u, %u bounces: rendering it again\n",
			path, scene_name, o->width, o->height, bounces);
	arena_temp_end(t);
	return match;
}

static int
get_reference(struct cli *c, struct mem *m, struct gpu *g, const struct scene *s, uint32_t max_bounces,
	      float **ref)
{
	uint32_t w, h;
	const char *scene_name = c->scene ? c->scene : "builtin:cornell";
	char path[1024];
	if (c->ref) {
		snprintf(path, sizeof(path), "%s", c->ref);
	} else {
		snprintf(path, sizeof(path), "%s/reference.pfm", c->out);
		struct stat sb;
		uint32_t ref_bounces = max_bounces > PT_DEFAULT_BOUNCES ? max_bounces : PT_DEFAULT_BOUNCES;
		bool cached = stat(path, &sb) == 0 &&
			      sidecar_matches(&m->permanent, path, scene_name, &c->render, ref_bounces);
		if (cached) {
			arena_temp t = arena_temp_begin(&m->permanent);
			float *tmp;
			cached = image_read_pfm(&m->permanent, path, &tmp, &w, &h) == 0 && w == c->render.width &&
				 h == c->render.height;
			arena_temp_end(t);
		}
		if (cached) {
			fprintf(stderr, "faust: accuracy: reusing %s\n", path);
		} else {
			struct render_options o = c->render;
			o.nee = true;
			o.pixel_filter = PIXEL_FILTER_BOX; /* the converged image, whatever the sweep's filters */
			o.bounces = ref_bounces;
			o.seed = c->render.seed ^ 0x9e3779b9u; /* samples independent of the sweep's */
			struct reference_options ro = {scene_name, 0, REFERENCE_DEFAULT_SPP, path, isatty(STDERR_FILENO) != 0};
			fprintf(stderr, "faust: accuracy: rendering the reference %s (%u spp, %u bounces, nee)\n", path,
				ro.spp, o.bounces);
			TRY(reference_render(g, m, s, &o, &ro));
		}
	}
	TRY(image_read_pfm(&m->permanent, path, ref, &w, &h));
	if (w != c->render.width || h != c->render.height)
		return err_fail(FAUST_EXIT_USAGE, "%s is %ux%u, the sweep is %ux%u", path, w, h, c->render.width,
				c->render.height);
	return 0;
}

/* >>output */
static int
open_out(const char *dir, const char *name, struct outfile *of)
{
	char path[OUTFILE_PATH_MAX];
	snprintf(path, sizeof(path), "%s/%s", dir, name);
	return outfile_open(of, path);
}

static void
mark_pareto(struct config *k, uint32_t n)
{
	for (uint32_t i = 0; i < n; i++) {
		k[i].pareto = isfinite(k[i].ms) && isfinite(k[i].rmse);
		for (uint32_t j = 0; j < n && k[i].pareto; j++)
			if (j != i && k[j].ms <= k[i].ms && k[j].rmse <= k[i].rmse &&
			    (k[j].ms < k[i].ms || k[j].rmse < k[i].rmse))
				k[i].pareto = false;
	}
}

static int
write_csv(const char *dir, const struct config *k, uint32_t n, uint32_t frames)
{
	struct outfile of;
	TRY(open_out(dir, "accuracy.csv", &of));
	FILE *f = of.fp;
	fprintf(f, "label,mode,spp,bounces,nee,iterations,history_tap,color_alpha,split_lighting,pixel_filter,taa,frames,"
		   "gpu_ms,rmse,relmse,ssim,pareto\n");
	for (uint32_t i = 0; i < n; i++)
		fprintf(f, "%s,%s,%u,%u,%u,%u,%u,%.3g,%u,%s,%u,%u,%.4f,%.6g,%.6g,%.6g,%d\n", k[i].label,
			mode_names[k[i].mode], k[i].spp, k[i].bounces, k[i].nee, k[i].iterations, k[i].history_tap,
			k[i].color_alpha, k[i].split, renderer_pixel_filter_names[k[i].filter], k[i].taa == TAA_ON, frames,
			k[i].ms, k[i].rmse, k[i].relmse, k[i].ssim, k[i].pareto);
	return outfile_commit(&of);
}

static int
write_json(const char *dir, const struct cli *c, const struct gpu *g, const struct config *k, uint32_t n,
	   uint32_t frames, const char *date)
{
	struct outfile of;
	TRY(open_out(dir, "accuracy.json", &of));
	struct json_writer w;
	json_init(&w, of.fp);
	json_object(&w, 0);
	json_kv_string(&w, "scene", c->scene ? c->scene : "builtin:cornell");
	json_kv_uint(&w, "width", c->render.width);
	json_kv_uint(&w, "height", c->render.height);
	json_kv_uint(&w, "frames", frames);
	json_kv_string(&w, "device", g->props.deviceName);
	json_kv_string(&w, "date", date);
	json_key(&w, "configs");
	json_array(&w, JSON_LINES);
	for (uint32_t i = 0; i < n; i++) {
		json_object(&w, 0);
		json_kv_string(&w, "label", k[i].label);
		json_kv_string(&w, "mode", mode_names[k[i].mode]);
		json_kv_uint(&w, "spp", k[i].spp);
		json_kv_uint(&w, "bounces", k[i].bounces);
		json_kv_bool(&w, "nee", k[i].nee);
		json_kv_uint(&w, "iterations", k[i].iterations);
		json_kv_uint(&w, "history_tap", k[i].history_tap);
		json_kv_double(&w, "color_alpha", k[i].color_alpha, "%.3g");
		json_kv_bool(&w, "split_lighting", k[i].split);
		json_kv_string(&w, "pixel_filter", renderer_pixel_filter_names[k[i].filter]);
		json_kv_bool(&w, "taa", k[i].taa == TAA_ON);
		json_kv_double(&w, "gpu_ms", k[i].ms, "%.6g");
		json_kv_double(&w, "rmse", k[i].rmse, "%.6g");
		json_kv_double(&w, "relmse", k[i].relmse, "%.6g");
		json_kv_double(&w, "ssim", k[i].ssim, "%.6g");
		json_kv_bool(&w, "pareto", k[i].pareto);
		json_key(&w, "rmse_per_frame");
		json_array(&w, 0);
		for (uint32_t fr = 0; fr < frames; fr++)
			json_double(&w, k[i].rmse_frame[fr], "%.6g");
		json_end(&w);
		json_end(&w);
	}
	json_finish(&w);
	return outfile_commit(&of);
}

static int
write_md(const char *dir, const struct cli *c, const struct gpu *g, const struct config *k, uint32_t n,
	 uint32_t frames, const char *date)
{
	struct outfile of;
	TRY(open_out(dir, "accuracy.md", &of));
	FILE *f = of.fp;
	fprintf(f, "# faust accuracy: %s, %ux%u, %u frames, %s, %s\n\n", c->scene ? c->scene : "builtin:cornell",
		c->render.width, c->render.height, frames, g->props.deviceName, date);
	fprintf(f, "| configuration | pixel filter | TAA | GPU ms/frame | RMSE | relMSE | SSIM | Pareto |\n"
		   "| --- | --- | --- | ---: | ---: | ---: | ---: | :---: |\n");
	for (uint32_t i = 0; i < n; i++)
		fprintf(f, "| %s | %s | %s | %.2f | %.4g | %.4g | %.4f | %s |\n", k[i].label,
			renderer_pixel_filter_names[k[i].filter], k[i].taa == TAA_ON ? "on" : "off", k[i].ms, k[i].rmse,
			k[i].relmse, k[i].ssim, k[i].pareto ? "yes" : "");
	return outfile_commit(&of);
}

/* >>plots: plain SVG, log-log axes */
enum { SVG_W = 720, SVG_H = 440, ML = 70, MR = 200, MT = 30, MB = 50 };

struct axis {
	double lo, hi; /* log10 */
	bool log;
	int p0, p1;    /* pixels */
};

static double
ax_map(const struct axis *a, double v)
{
	double x = a->log ? log10(fmax(v, 1e-30)) : v;
	return a->p0 + (x - a->lo) / (a->hi - a->lo) * (a->p1 - a->p0);
}

static void
ax_fit(struct axis *a, double lo, double hi, bool lg, int p0, int p1)
{
	a->log = lg;
	if (lg) {
		lo = log10(fmax(lo, 1e-30));
		hi = log10(fmax(hi, 1e-30));
	}
	double pad = (hi - lo) * 0.08 + (lg ? 0.05 : 0.5);
	a->lo = lo - pad;
	a->hi = hi + pad;
	a->p0 = p0;
	a->p1 = p1;
}

static void
svg_axes(FILE *f, const struct axis *x, const struct axis *y, const char *xl, const char *yl, const char *title)
{
	fprintf(f, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" font-family=\"sans-serif\" "
		   "font-size=\"11\">\n<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
		SVG_W, SVG_H);
	fprintf(f, "<text x=\"%d\" y=\"18\" font-size=\"13\">%s</text>\n", ML, title);
	fprintf(f, "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"black\"/>\n", ML, MT,
		SVG_W - ML - MR, SVG_H - MT - MB);
	for (int i = 0; i <= 4; i++) {
		double tx = x->lo + (x->hi - x->lo) * i / 4, ty = y->lo + (y->hi - y->lo) * i / 4;
		double vx = x->log ? pow(10, tx) : tx, vy = y->log ? pow(10, ty) : ty;
		double px = x->p0 + (x->p1 - x->p0) * i / 4.0, py = y->p0 + (y->p1 - y->p0) * i / 4.0;
		fprintf(f, "<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\" stroke=\"#ddd\"/>\n", px, MT, px,
			SVG_H - MB);
		fprintf(f, "<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%.3g</text>\n", px, SVG_H - MB + 14, vx);
		fprintf(f, "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#ddd\"/>\n", ML, py, SVG_W - MR,
			py);
		fprintf(f, "<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">%.3g</text>\n", ML - 4, py + 4, vy);
	}
	fprintf(f, "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">%s</text>\n", (ML + SVG_W - MR) / 2, SVG_H - 12, xl);
	fprintf(f, "<text x=\"14\" y=\"%d\" transform=\"rotate(-90 14 %d)\" text-anchor=\"middle\">%s</text>\n",
		(MT + SVG_H - MB) / 2, (MT + SVG_H - MB) / 2, yl);
}

static int
write_scatter(const char *dir, const struct config *k, uint32_t n, uint32_t frames)
{
	struct outfile of;
	TRY(open_out(dir, "accuracy.svg", &of));
	FILE *f = of.fp;
	double xl = INFINITY, xh = -INFINITY, yl = INFINITY, yh = -INFINITY;
	for (uint32_t i = 0; i < n; i++) {
		if (!isfinite(k[i].ms) || !isfinite(k[i].rmse))
			continue;
		xl = fmin(xl, k[i].ms), xh = fmax(xh, k[i].ms);
		yl = fmin(yl, k[i].rmse), yh = fmax(yh, k[i].rmse);
	}
	if (!(xl <= xh)) {
		xl = yl = 1;
		xh = yh = 10;
	}
	struct axis ax, ay;
	ax_fit(&ax, xl, xh, true, ML, SVG_W - MR);
	ax_fit(&ay, yl, yh, true, SVG_H - MB, MT);
	char title[128];
	snprintf(title, sizeof(title), "RMSE after %u frames vs GPU time per frame (Pareto front in red)", frames);
	svg_axes(f, &ax, &ay, "GPU ms per frame (log)", "RMSE vs reference (log)", title);
	/* a 33 ms budget line when it is in range */
	double b = log10(33.0);
	if (b > ax.lo && b < ax.hi) {
		double px = ax_map(&ax, 33.0);
		fprintf(f, "<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\" stroke=\"#36c\" stroke-dasharray=\"4 3\"/>\n"
			   "<text x=\"%.1f\" y=\"%d\" fill=\"#36c\">33 ms</text>\n",
			px, MT, px, SVG_H - MB, px + 3, MT + 12);
	}
	/* the front, joined in order of time */
	fprintf(f, "<polyline fill=\"none\" stroke=\"#c00\" stroke-width=\"1.5\" points=\"");
	double last = -INFINITY;
	for (uint32_t step = 0; step < n; step++) {
		int best = -1;
		for (uint32_t i = 0; i < n; i++)
			if (k[i].pareto && k[i].ms > last && (best < 0 || k[i].ms < k[best].ms))
				best = (int)i;
		if (best < 0)
			break;
		last = k[best].ms;
		fprintf(f, "%.1f,%.1f ", ax_map(&ax, k[best].ms), ax_map(&ay, k[best].rmse));
	}
	fprintf(f, "\"/>\n");
	for (uint32_t i = 0; i < n; i++) {
		if (!isfinite(k[i].ms) || !isfinite(k[i].rmse))
			continue;
		double px = ax_map(&ax, k[i].ms), py = ax_map(&ay, k[i].rmse);
		if (k[i].pareto)
			fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4\" fill=\"#c00\"/>\n<text x=\"%.1f\" y=\"%.1f\" "
				   "fill=\"#c00\">%s</text>\n",
				px, py, px + 6, py - 4, k[i].label);
		else
			fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3.5\" fill=\"none\" stroke=\"#666\"><title>%s</title></circle>\n",
				px, py, k[i].label);
	}
	fprintf(f, "</svg>\n");
	return outfile_commit(&of);
}

static int
write_recovery(const char *dir, const struct config *k, uint32_t n, uint32_t frames)
{
	static const char *const palette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
					      "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
	struct outfile of;
	TRY(open_out(dir, "recovery.svg", &of));
	FILE *f = of.fp;
	double yl = INFINITY, yh = -INFINITY;
	for (uint32_t i = 0; i < n; i++)
		for (uint32_t fr = 0; fr < frames; fr++)
			if (isfinite(k[i].rmse_frame[fr]) && k[i].rmse_frame[fr] > 0) {
				yl = fmin(yl, k[i].rmse_frame[fr]);
				yh = fmax(yh, k[i].rmse_frame[fr]);
			}
	if (!(yl <= yh))
		yl = 1, yh = 10;
	struct axis ax, ay;
	ax_fit(&ax, 0, frames > 1 ? frames - 1 : 1, false, ML, SVG_W - MR);
	ax_fit(&ay, yl, yh, true, SVG_H - MB, MT);
	svg_axes(f, &ax, &ay, "frames since the cut (history reset at frame 0)", "RMSE vs reference (log)",
		 "Recovery after a camera cut: RMSE per frame");
	for (uint32_t i = 0; i < n; i++) {
		const char *col = palette[i % ARRAY_SIZE(palette)];
		fprintf(f, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\" points=\"", col);
		for (uint32_t fr = 0; fr < frames; fr++)
			if (isfinite(k[i].rmse_frame[fr]) && k[i].rmse_frame[fr] > 0)
				fprintf(f, "%.1f,%.1f ", ax_map(&ax, fr), ax_map(&ay, k[i].rmse_frame[fr]));
		fprintf(f, "\"/>\n");
		if (i < 24)
			fprintf(f, "<line x1=\"%d\" y1=\"%u\" x2=\"%d\" y2=\"%u\" stroke=\"%s\" stroke-width=\"2\"/>"
				   "<text x=\"%d\" y=\"%u\">%s</text>\n",
				SVG_W - MR + 8, MT + 6 + 15 * i, SVG_W - MR + 26, MT + 6 + 15 * i, col, SVG_W - MR + 30,
				MT + 10 + 15 * i, k[i].label);
	}
	fprintf(f, "</svg>\n");
	return outfile_commit(&of);
}

/* "svgf 1spp b4 nee i5 t1 a0.2 split": what differs between configurations */
static void
config_label(struct config *q)
{
	size_t cap = sizeof(q->label);
	int len = snprintf(q->label, cap, "%s %uspp b%u%s", mode_names[q->mode], q->spp, q->bounces,
			   q->nee ? " nee" : "");
	size_t L = (size_t)(len > 0 ? len : 0);
	if (q->mode == SVGF_MODE_SVGF && L < cap)
		len = snprintf(q->label + L, cap - L, " i%u t%u a%.2g", q->iterations, q->history_tap, q->color_alpha);
	else if (q->mode == SVGF_MODE_TEMPORAL && L < cap)
		len = snprintf(q->label + L, cap - L, " a%.2g", q->color_alpha);
	else
		len = 0;
	L += (size_t)(len > 0 ? len : 0);
	if (q->split && L < cap)
		L += (size_t)snprintf(q->label + L, cap - L, " split");
	/* >>antialiasing: the defaults (box, TAA in the filtered modes) unnamed */
	if (q->filter != PIXEL_FILTER_BOX && L < cap)
		L += (size_t)snprintf(q->label + L, cap - L, " %s", renderer_pixel_filter_names[q->filter]);
	if (q->mode != SVGF_MODE_RAW && q->taa != TAA_ON && L < cap)
		snprintf(q->label + L, cap - L, " noTAA");
}

int
accuracy_run(struct cli *c, struct mem *m, struct gpu *g)
{
	if (!cli_given(c, "--out"))
		c->out = "accuracy";
	if (c->lag)
		return lag_run(c, m, g); /* >>lag scenario */
	uint32_t frames = c->frames ? c->frames : ACCURACY_DEFAULT_FRAMES;
	struct list spp, bounces, nee, mode, iters, tap, alpha, split, filter, taa;
	TRY(parse_list("--spp", c->acc_spp, "1,4", NULL, 1, 65536, &spp));
	TRY(parse_list("--bounces", c->acc_bounces, "4", NULL, 0, PT_MAX_BOUNCES, &bounces));
	TRY(parse_list("--nee", c->acc_nee, "0,1", NULL, 0, 1, &nee));
	TRY(parse_list("--mode", c->acc_mode, "raw,svgf", mode_names, 0, 2, &mode));
	TRY(parse_list("--iterations", c->acc_iterations, "5", NULL, 0, SV_MAX_ITERATIONS, &iters));
	TRY(parse_list("--history-tap", c->acc_history_tap, "1", NULL, 0, SV_MAX_ITERATIONS, &tap));
	TRY(parse_list("--color-alpha", c->acc_color_alpha, "0.2", NULL, 0, 1, &alpha));
	TRY(parse_list("--split-lighting", c->acc_split, "0,1", NULL, 0, 1, &split));
	TRY(parse_list("--pixel-filter", c->acc_pixel_filter, "box", renderer_pixel_filter_names, PIXEL_FILTER_BOX,
		       PIXEL_FILTER_NONE, &filter));
	TRY(parse_list("--taa", c->acc_taa, "on", renderer_taa_names, TAA_ON, TAA_OFF, &taa));
	/* svgf runs every pair of the two lists: a tap past an iteration count
	 * is refused, as the settings table refuses one (never clamped) */
	for (uint32_t a = 0; a < mode.n; a++)
		for (uint32_t i = 0; mode.v[a] == SVGF_MODE_SVGF && i < iters.n; i++)
			for (uint32_t t = 0; t < tap.n; t++)
				if (tap.v[t] > iters.v[i])
					return err_fail(FAUST_EXIT_USAGE,
							"--history-tap %g must be at most --iterations %g (svgf runs every pair)",
							tap.v[t], iters.v[i]);
	/* the grid, one odometer per mode (the last dimension turns fastest):
	 * options a mode does not use take their first value only; raw has
	 * nothing to split and no TAA */
	enum { D_BOUNCES, D_NEE, D_SPP, D_ITERS, D_TAP, D_ALPHA, D_SPLIT, D_FILTER, D_TAA, D_COUNT };
	const struct list *dim[D_COUNT] = {&bounces, &nee, &spp, &iters, &tap, &alpha, &split, &filter, &taa};
	struct config *k = arena_push(&m->permanent, struct config, ACCURACY_MAX_CONFIGS);
	uint32_t n = 0;
	uint32_t max_b = 0;
	for (uint32_t a = 0; a < mode.n; a++) {
		uint32_t md = (uint32_t)mode.v[a];
		uint32_t count[D_COUNT], at[D_COUNT] = {0};
		for (uint32_t d = 0; d < D_COUNT; d++)
			count[d] = dim[d]->n;
		if (md != SVGF_MODE_SVGF)
			count[D_ITERS] = count[D_TAP] = 1;
		if (md == SVGF_MODE_RAW)
			count[D_ALPHA] = count[D_SPLIT] = count[D_TAA] = 1;
		for (;;) {
			if (n == ACCURACY_MAX_CONFIGS)
				return err_fail(FAUST_EXIT_USAGE, "accuracy: more than %d configurations", ACCURACY_MAX_CONFIGS);
			struct config *q = &k[n++];
			memset(q, 0, sizeof(*q));
			q->mode = md;
			q->spp = (uint32_t)spp.v[at[D_SPP]];
			q->bounces = (uint32_t)bounces.v[at[D_BOUNCES]];
			q->nee = (uint32_t)nee.v[at[D_NEE]];
			q->iterations = (uint32_t)iters.v[at[D_ITERS]];
			q->history_tap = (uint32_t)tap.v[at[D_TAP]];
			q->color_alpha = (float)alpha.v[at[D_ALPHA]];
			q->split = md == SVGF_MODE_RAW ? 0 : (uint32_t)split.v[at[D_SPLIT]];
			q->filter = (uint32_t)filter.v[at[D_FILTER]];
			q->taa = md == SVGF_MODE_RAW ? TAA_OFF : (uint32_t)taa.v[at[D_TAA]];
			if (q->bounces > max_b)
				max_b = q->bounces;
			config_label(q);
			uint32_t d = D_COUNT;
			while (d-- > 0 && ++at[d] == count[d])
				at[d] = 0;
			if (d == UINT32_MAX)
				break; /* every digit wrapped */
		}
	}
	if (mkdir(c->out, 0755) != 0 && errno != EEXIST)
		return err_fail(FAUST_EXIT_IO, "%s: %s", c->out, strerror(errno));
	struct scene s;
	TRY(scene_open(&m->permanent, c->scene, &s));
	float *ref;
	TRY(get_reference(c, m, g, &s, max_b, &ref));
	for (uint32_t i = 0; i < n; i++) {
		int st = run_config(m, g, &s, &c->render, frames, ref, &k[i]);
		if (st == FAUST_EXIT_STOPPED)
			fprintf(stderr, "faust: accuracy: stopped by %s in configuration %u of %u; no table written\n",
				sig_name(sig_stop()), i + 1, n);
		TRY(st);
		fprintf(stderr, "faust: accuracy [%u/%u] %-32s %8.2f ms  RMSE %.4g  relMSE %.4g  SSIM %.4f\n", i + 1, n,
			k[i].label, k[i].ms, k[i].rmse, k[i].relmse, k[i].ssim);
	}
	mark_pareto(k, n);
	char date[32];
	time_t now = time(NULL);
	struct tm tm;
	gmtime_r(&now, &tm);
	strftime(date, sizeof(date), "%Y-%m-%dT%H:%M:%SZ", &tm);
	TRY(write_csv(c->out, k, n, frames));
	TRY(write_json(c->out, c, g, k, n, frames, date));
	TRY(write_md(c->out, c, g, k, n, frames, date));
	TRY(write_scatter(c->out, k, n, frames));
	TRY(write_recovery(c->out, k, n, frames));
	fprintf(stderr, "faust: accuracy: %u configurations; %s/accuracy.{csv,json,md,svg}, %s/recovery.svg\n", n,
		c->out, c->out);
	return 0;
}
