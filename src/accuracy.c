/* accuracy.c: faust accuracy (see accuracy.h). */
#include "accuracy.h"

#include "err.h"
#include "json.h"
#include "outfile.h"
#include "settings.h"
#include "sig.h"
#include "image.h"
#include "lag.h"
#include "metrics.h"
#include "reference.h"
#include "svgf.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define LIST_MAX 16
#define MODE_BIT(m) (1u << (m))
#define ALL_MODES (MODE_BIT(SVGF_MODE_RAW) | MODE_BIT(SVGF_MODE_TEMPORAL) | MODE_BIT(SVGF_MODE_SVGF))
#define FILTERED_MODES (MODE_BIT(SVGF_MODE_TEMPORAL) | MODE_BIT(SVGF_MODE_SVGF))
#define CLI_LIST(f) offsetof(struct cli, f)
#define RO(f) offsetof(struct render_options, f)
#define TILES (ACCURACY_TILES_X * ACCURACY_TILES_Y)

/* >>dimensions: every setting the sweep varies, one row each. A row is
 * the option's list (its text in struct cli; the settings table has the
 * option), how a value is read, which modes use it (the others take
 * `unused`, NAN meaning the list's first value, and leave it out of the
 * label), where it goes in render_options, and how the label and the
 * CSV/JSON column show it. The grid runs every combination, the last
 * row turning fastest; a new dimension is a new row (and its list's
 * field in struct cli and row in settings.c). */
enum field_type { F_U32, F_FLOAT, F_BOOL };

struct dim {
	const char *opt;          /* --spp */
	const char *column;       /* CSV and JSON */
	size_t list;              /* CLI_LIST(acc_*): the comma list's text */
	const char *const *names; /* value i is names[i] (NULL-terminated); NULL: numbers */
	double lo, hi;            /* allowed values */
	uint32_t modes;           /* MODE_BITs of the modes that use it */
	double unused;            /* the other modes' value; NAN: the list's first */
	size_t field;             /* RO(...) */
	enum field_type type;
	const char *pre, *post;   /* label: pre, the value, post; or with tags, tags[value] */
	const char *const *tags;
	double quiet;             /* a value the label leaves out (the default; 0: none) */
};

static const char *const mode_names[] = {"raw", "temporal", "svgf", NULL};
static const char *const nee_tags[] = {"", " nee"};
static const char *const split_tags[] = {"", " split"};
static const char *const grad_tags[] = {"", " grad"};
/* >>antialiasing: the defaults (box, TAA in the filtered modes) unnamed */
static const char *const filter_tags[] = {[PIXEL_FILTER_BOX] = "", [PIXEL_FILTER_GAUSSIAN] = " gaussian",
					  [PIXEL_FILTER_NONE] = " none"};
static const char *const taa_tags[] = {[TAA_AUTO] = "", [TAA_ON] = "", [TAA_OFF] = " noTAA"};
/* the device's kernel (auto) unnamed, as build_grid labels it */
static const char *const kernel_tags[] = {[SVGF_KERNEL_AUTO] = "", [SVGF_KERNEL_5X5] = " 5x5",
					  [SVGF_KERNEL_3X3] = " 3x3", [SVGF_KERNEL_3X3_ONCE] = " 3x3-once",
					  [SVGF_KERNEL_ALL] = ""};
static const char *const lvar_tags[] = {[SIGMA_L_BOTH] = "", [SIGMA_L_CENTRE] = " lcentre"};

enum {
	D_MODE, D_SPP, D_BOUNCES, D_NEE, D_ITERS, D_KERNEL, D_TAP, D_ALPHA, D_MALPHA, D_SIGMA_L, D_LVAR, D_FIREFLY,
	D_SPLIT, D_GRAD, D_FILTER, D_TAA, D_GAMMA, D_COUNT
};

static const struct dim dims[D_COUNT] = {
	[D_MODE] = {"--mode", "mode", CLI_LIST(acc_mode), mode_names, SVGF_MODE_RAW, SVGF_MODE_SVGF, ALL_MODES, NAN,
		    RO(mode), F_U32, NULL, NULL, mode_names},
	[D_SPP] = {"--spp", "spp", CLI_LIST(acc_spp), NULL, 1, 65536, ALL_MODES, NAN, RO(spp), F_U32, " ", "spp", NULL},
	[D_BOUNCES] = {"--bounces", "bounces", CLI_LIST(acc_bounces), NULL, 0, PT_MAX_BOUNCES, ALL_MODES, NAN,
		       RO(bounces), F_U32, " b", "", NULL},
	[D_NEE] = {"--nee", "nee", CLI_LIST(acc_nee), NULL, 0, 1, ALL_MODES, NAN, RO(nee), F_BOOL, NULL, NULL, nee_tags},
	[D_ITERS] = {"--iterations", "iterations", CLI_LIST(acc_iterations), NULL, 0, SV_MAX_ITERATIONS,
		     MODE_BIT(SVGF_MODE_SVGF), NAN, RO(iterations), F_U32, " i", "", NULL},
	[D_KERNEL] = {"--atrous-kernel", "atrous_kernel", CLI_LIST(acc_atrous_kernel), settings_atrous_kernel_names,
		      SVGF_KERNEL_AUTO, SVGF_KERNEL_LAST, MODE_BIT(SVGF_MODE_SVGF), NAN, RO(atrous_kernel), F_U32, NULL, NULL,
		      kernel_tags},
	[D_TAP] = {"--history-tap", "history_tap", CLI_LIST(acc_history_tap), NULL, 0, SV_MAX_ITERATIONS,
		   MODE_BIT(SVGF_MODE_SVGF), NAN, RO(history_tap), F_U32, " t", "", NULL},
	[D_ALPHA] = {"--color-alpha", "color_alpha", CLI_LIST(acc_color_alpha), NULL, 0, 1, FILTERED_MODES, NAN,
		     RO(color_alpha), F_FLOAT, " a", "", NULL},
	[D_MALPHA] = {"--moments-alpha", "moments_alpha", CLI_LIST(acc_moments_alpha), NULL, 0, 1, FILTERED_MODES, NAN,
		      RO(moments_alpha), F_FLOAT, " m", "", NULL, 0.2},
	[D_SIGMA_L] = {"--sigma-l", "sigma_l", CLI_LIST(acc_sigma_l), NULL, 0, 1e6, MODE_BIT(SVGF_MODE_SVGF), NAN,
		       RO(sigma_l), F_FLOAT, " l", "", NULL, SV_SIGMA_L},
	[D_LVAR] = {"--sigma-l-variance", "sigma_l_variance", CLI_LIST(acc_lvar), settings_sigma_l_variance_names, SIGMA_L_BOTH,
		    SIGMA_L_CENTRE, MODE_BIT(SVGF_MODE_SVGF), NAN, RO(sigma_l_variance), F_U32, NULL, NULL, lvar_tags, 0},
	[D_FIREFLY] = {"--firefly-clamp", "firefly_clamp", CLI_LIST(acc_firefly), NULL, 1, 1e6, FILTERED_MODES, NAN,
		       RO(firefly_k), F_FLOAT, " f", "", NULL, SV_FIREFLY_K},
	/* raw has nothing to split and no TAA */
	[D_SPLIT] = {"--split-lighting", "split_lighting", CLI_LIST(acc_split), NULL, 0, 1, FILTERED_MODES, 0,
		     RO(split_lighting), F_BOOL, NULL, NULL, split_tags},
	[D_GRAD] = {"--temporal-gradients", "temporal_gradients", CLI_LIST(acc_gradients), NULL, 0, 1, FILTERED_MODES, 0,
		    RO(temporal_gradients), F_BOOL, NULL, NULL, grad_tags},
	[D_FILTER] = {"--pixel-filter", "pixel_filter", CLI_LIST(acc_pixel_filter), settings_pixel_filter_names,
		      PIXEL_FILTER_BOX, PIXEL_FILTER_NONE, ALL_MODES, NAN, RO(pixel_filter), F_U32, NULL, NULL, filter_tags},
	[D_TAA] = {"--taa", "taa", CLI_LIST(acc_taa), settings_taa_names, TAA_ON, TAA_OFF, FILTERED_MODES, TAA_OFF,
		   RO(taa), F_U32, NULL, NULL, taa_tags},
	[D_GAMMA] = {"--taa-gamma", "taa_gamma", CLI_LIST(acc_taa_gamma), NULL, 0.25, 100, FILTERED_MODES, NAN,
		     RO(taa_gamma), F_FLOAT, " g", "", NULL, TAA_GAMMA},
};

struct list {
	uint32_t n;
	double v[LIST_MAX];
};

/* >>metrics: what each seed's last frame gives (RMSE is reported as the
 * root of the MSE's mean and interval) */
enum { M_MSE, M_RELMSE, M_SSIM, M_SSIM_TM, M_BRIGHT, M_COUNT };

struct config {
	uint32_t mode;
	double v[D_COUNT]; /* the value of each dimension */
	char label[96];
	double *seed[M_COUNT];    /* per seed */
	double *tile;             /* per seed, TILES ratios of tile brightness to the reference's */
	double *mse_frame;        /* frames: MSE per frame since the cut, mean over seeds */
	double ms;                /* ms per frame (--cost): the mean of the seeds' (or --times rounds') */
	struct metrics_interval t; /* its 95% interval over those seeds or rounds */
	uint32_t timed;           /* timed frames */
	double *round_ms;         /* --timing: each round's median GPU ms, */
	double *round_cpu;        /* and its process CPU ms a frame */
	struct metrics_interval cpu; /* --timing: the CPU ms' interval */
	struct metrics_interval iv[M_COUNT], tile_iv[TILES];
	double rmse, rmse_lo, rmse_hi;
	double tile_lo, tile_hi;  /* the darkest and brightest tile's mean ratio */
	double bias_rmse, noise_rmse;
	bool pareto;
};

/* "1,4,16", or with names (NULL-terminated) "raw,svgf" as indices, into l */
static int
parse_list(const char *opt, const char *s, const char *const *names, double lo, double hi, struct list *l)
{
	l->n = 0;
	const char *p = s ? s : "";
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

static bool
uses(const struct config *q, uint32_t d)
{
	return (dims[d].modes & MODE_BIT(q->mode)) != 0;
}

/* the configuration's values into render options */
static void
apply(const struct config *q, struct render_options *o)
{
	for (uint32_t d = 0; d < D_COUNT; d++) {
		char *f = (char *)o + dims[d].field;
		if (dims[d].type == F_U32)
			*(uint32_t *)(void *)f = (uint32_t)q->v[d];
		else if (dims[d].type == F_FLOAT)
			*(float *)(void *)f = (float)q->v[d];
		else
			*(bool *)(void *)f = q->v[d] != 0;
	}
}

/* "svgf 1spp b4 nee i5 t1 a0.2 split": the dimensions the mode uses */
static void
config_label(struct config *q)
{
	size_t cap = sizeof(q->label), len = 0;
	q->label[0] = '\0';
	for (uint32_t d = 0; d < D_COUNT && len < cap; d++) {
		const struct dim *x = &dims[d];
		if (!uses(q, d) || (!x->tags && x->quiet != 0 && q->v[d] == x->quiet))
			continue;
		char num[24];
		if (x->type == F_FLOAT)
			snprintf(num, sizeof(num), "%.2g", q->v[d]);
		else
			snprintf(num, sizeof(num), "%u", (uint32_t)q->v[d]);
		int w = x->tags ? snprintf(q->label + len, cap - len, "%s", x->tags[(uint32_t)q->v[d]])
				: snprintf(q->label + len, cap - len, "%s%s%s", x->pre, num, x->post);
		len += w > 0 ? (size_t)w : 0;
	}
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

/* >>run: one renderer per configuration; each seed starts at a camera cut
 * (renderer_restart), so only the first seed's first frames warm up */
struct target {
	const float *ref, *ref_tm; /* the reference, linear and tonemapped */
	double ref_mean;           /* its mean luminance */
	double ref_tile[TILES];
};

static int
run_config(struct mem *m, struct gpu *g, const struct scene *s, const struct render_options *base,
	   uint32_t frames, uint32_t seeds, const struct target *ref, struct config *k)
{
	struct render_options o = *base;
	apply(k, &o);
	o.accumulate = false;
	uint32_t w = o.width, h = o.height;
	size_t px = (size_t)w * h;
	for (uint32_t i = 0; i < M_COUNT; i++)
		k->seed[i] = arena_push(&m->permanent, double, seeds);
	k->tile = arena_push(&m->permanent, double, (size_t)seeds * TILES);
	k->mse_frame = arena_push(&m->permanent, double, frames);
	arena_temp t = arena_temp_begin(&m->permanent);
	float *rgb = arena_push(&m->permanent, float, px * 3);
	float *tm = arena_push(&m->permanent, float, px * 3);
	/* Welford over seeds per sample of the last frame: bias apart from noise */
	double *mean = arena_push(&m->permanent, double, px * 3);
	double *m2 = arena_push(&m->permanent, double, px * 3);
	double *ms = arena_push(&m->permanent, double, (size_t)frames * seeds);
	double seed_ms[ACCURACY_MAX_SEEDS];
	uint32_t timed_seeds = 0;
	/* raw keeps no history: every frame is a fresh estimate of the same
	 * image, so one frame a seed measures it (after the renderer's
	 * warm-up, in the first), and its RMSE per frame is that at every frame */
	bool raw = k->mode == SVGF_MODE_RAW;
	memset(mean, 0, px * 3 * sizeof(double));
	memset(m2, 0, px * 3 * sizeof(double));
	memset(k->mse_frame, 0, frames * sizeof(double));
	o.seed = base->seed;
	struct renderer r;
	TRY(renderer_create(&r, g, m, s, &o));
	int st = 0;
	uint32_t got = 0, done = 0;
	for (uint32_t sd = 0; sd < seeds && st == 0; sd++) {
		if (sd > 0)
			renderer_restart(&r, base->seed + sd);
		uint32_t first = got, nf = !raw ? frames : sd == 0 ? 1 + ACCURACY_WARMUP : 1;
		for (uint32_t f = 0; f < nf && st == 0; f++, done++) {
			const float *hdr;
			st = renderer_frame(&r, 0.0, 0.0);
			if (st == 0)
				st = renderer_read(&r, NULL, &hdr);
			if (st != 0)
				break;
			rgba_to_rgb(hdr, rgb, px);
			if (!raw)
				k->mse_frame[f] += metrics_mse(rgb, ref->ref, w, h) / seeds;
			/* renderer_read waited for this frame: its timestamps */
			double total = 0;
			for (uint32_t i = 0; i < RENDER_TIMER_COUNT; i++)
				total += r.last_ms[i];
			if (done >= ACCURACY_WARMUP && r.timing_ready)
				ms[got++] = total;
		}
		if (st != 0)
			break;
		if (got > first) {
			qsort(ms + first, got - first, sizeof(double), cmp_double);
			seed_ms[timed_seeds++] = ms[first + (got - first) / 2];
		}
		k->seed[M_MSE][sd] = metrics_mse(rgb, ref->ref, w, h);
		for (uint32_t f = 0; raw && f < frames; f++)
			k->mse_frame[f] += k->seed[M_MSE][sd] / seeds;
		k->seed[M_RELMSE][sd] = metrics_relmse(rgb, ref->ref, w, h);
		k->seed[M_SSIM][sd] = metrics_ssim(&m->frame, rgb, ref->ref, w, h, 1.0);
		double tiles[TILES];
		metrics_tile_luminance(rgb, w, h, 1, 1, tiles);
		k->seed[M_BRIGHT][sd] = tiles[0] / ref->ref_mean;
		metrics_tile_luminance(rgb, w, h, ACCURACY_TILES_X, ACCURACY_TILES_Y, tiles);
		for (uint32_t i = 0; i < TILES; i++)
			k->tile[(size_t)sd * TILES + i] = tiles[i] / ref->ref_tile[i];
		metrics_tonemap(rgb, tm, px * 3);
		k->seed[M_SSIM_TM][sd] = metrics_ssim(&m->frame, tm, ref->ref_tm, w, h, 1.0);
		for (size_t i = 0; i < px * 3; i++) {
			double d = (double)rgb[i] - mean[i];
			mean[i] += d / (sd + 1);
			m2[i] += d * ((double)rgb[i] - mean[i]);
		}
	}
	renderer_destroy(&r);
	if (st == 0) {
		metrics_interval(seed_ms, timed_seeds, &k->t);
		k->ms = k->t.mean;
		k->timed = got;
		for (uint32_t i = 0; i < M_COUNT; i++)
			metrics_interval(k->seed[i], seeds, &k->iv[i]);
		k->rmse = sqrt(k->iv[M_MSE].mean);
		k->rmse_lo = sqrt(fmax(k->iv[M_MSE].lo, 0.0));
		k->rmse_hi = sqrt(k->iv[M_MSE].hi);
		k->tile_lo = INFINITY, k->tile_hi = -INFINITY;
		double col[ACCURACY_MAX_SEEDS];
		for (uint32_t i = 0; i < TILES; i++) {
			for (uint32_t sd = 0; sd < seeds; sd++)
				col[sd] = k->tile[(size_t)sd * TILES + i];
			metrics_interval(col, seeds, &k->tile_iv[i]);
			k->tile_lo = fmin(k->tile_lo, k->tile_iv[i].mean);
			k->tile_hi = fmax(k->tile_hi, k->tile_iv[i].mean);
		}
		/* E|mean - ref|^2 = bias^2 + var / K, and s^2 estimates var */
		double e2 = 0, var = 0;
		for (size_t i = 0; i < px * 3; i++) {
			double d = mean[i] - (double)ref->ref[i];
			e2 += d * d;
			var += m2[i] / (seeds - 1);
		}
		e2 /= (double)(px * 3);
		var /= (double)(px * 3);
		k->noise_rmse = sqrt(var);
		k->bias_rmse = sqrt(fmax(e2 - var / seeds, 0.0));
	}
	arena_temp_end(t);
	return st;
}

/* >>timing: --timing times the grid alone, in alternating rounds (each
 * configuration's renderer made, warmed up and timed in turn, the order
 * reversed every other round, so a drifting load falls on all alike);
 * --times takes those times back into the error sweep. The kiosk's way:
 * no readback, frames in flight. */
/* Waits for the queue, then the process's CPU ms so far. */
static int
queue_idle_cpu_ms(struct gpu *g, double *ms)
{
	VkResult w = vkQueueWaitIdle(g->queue);
	if (w != VK_SUCCESS)
		return gpu_fail(w, "vkQueueWaitIdle", __FILE__, __LINE__);
	struct timespec ts;
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	*ms = (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
	return 0;
}

static int
time_config(struct mem *m, struct gpu *g, const struct scene *s, const struct render_options *base, uint32_t frames,
	    uint32_t seed, struct config *q, double *block_ms, double *block_cpu)
{
	struct render_options o = *base;
	apply(q, &o);
	o.accumulate = false;
	o.no_readback = true;
	o.seed = seed;
	arena_temp t = arena_temp_begin(&m->frame);
	double *v = arena_push(&m->frame, double, frames);
	struct renderer r;
	int st = renderer_create(&r, g, m, s, &o);
	if (st != 0) {
		arena_temp_end(t);
		return st;
	}
	uint32_t got = 0;
	double c0 = 0;
	for (uint32_t f = 0; f < ACCURACY_WARMUP + FRAME_LAG + frames && st == 0; f++) {
		/* the CPU time of the timed frames' work, every thread's: on
		 * lavapipe that is the device's, and it moves far less than the
		 * clock with what else a shared machine runs */
		if (f == ACCURACY_WARMUP + FRAME_LAG)
			st = queue_idle_cpu_ms(g, &c0);
		if (st == 0)
			st = renderer_frame(&r, 0.0, 0.0);
		/* renderer_frame read the timestamps of the frame FRAME_LAG back */
		if (st == 0 && f >= ACCURACY_WARMUP + FRAME_LAG && r.timing_ready && got < frames) {
			double total = 0;
			for (uint32_t i = 0; i < RENDER_TIMER_COUNT; i++)
				total += r.last_ms[i];
			v[got++] = total;
		}
	}
	double c1 = 0;
	if (st == 0)
		st = queue_idle_cpu_ms(g, &c1);
	*block_cpu = (c1 - c0) / frames;
	renderer_destroy(&r);
	qsort(v, got, sizeof(double), cmp_double);
	*block_ms = got ? v[got / 2] : NAN;
	q->timed += got;
	arena_temp_end(t);
	return st;
}

static int
time_grid(const struct cli *c, struct mem *m, struct gpu *g, const struct scene *s, uint32_t frames,
	  struct config *k, uint32_t n)
{
	uint32_t rounds = c->bench_rounds;
	for (uint32_t i = 0; i < n; i++) {
		k[i].round_ms = arena_push(&m->permanent, double, rounds);
		k[i].round_cpu = arena_push(&m->permanent, double, rounds);
	}
	for (uint32_t rd = 0; rd < rounds; rd++) {
		for (uint32_t j = 0; j < n; j++) {
			uint32_t i = rd % 2 ? n - 1 - j : j;
			int st = time_config(m, g, s, &c->render, frames, c->render.seed + rd, &k[i], &k[i].round_ms[rd],
					    &k[i].round_cpu[rd]);
			if (st == FAUST_EXIT_STOPPED)
				fprintf(stderr, "faust: accuracy: stopped by %s in round %u; no timing written\n",
					sig_name(sig_stop()), rd + 1);
			TRY(st);
		}
		fprintf(stderr, "faust: accuracy: timing round %u of %u done\n", rd + 1, rounds);
	}
	for (uint32_t i = 0; i < n; i++) {
		metrics_interval(k[i].round_ms, rounds, &k[i].t);
		metrics_interval(k[i].round_cpu, rounds, &k[i].cpu);
		k[i].ms = k[i].t.mean;
		fprintf(stderr, "faust: accuracy [%u/%u] %-32s GPU %8.3f ms [%.3f, %.3f], CPU %8.3f ms [%.3f, %.3f] over %u rounds\n",
			i + 1, n, k[i].label, k[i].ms, k[i].t.lo, k[i].t.hi, k[i].cpu.mean, k[i].cpu.lo, k[i].cpu.hi, rounds);
	}
	return 0;
}

/* "GPU" or "CPU" */
static const char *
cost_name(const struct cli *c)
{
	return c->acc_cost == ACCURACY_COST_CPU ? "CPU" : "GPU";
}

/* "gpu_ms" or "cpu_ms": the time --cost names, as the CSV and JSON call it */
static const char *
cost_key(const struct cli *c)
{
	return c->acc_cost == ACCURACY_COST_CPU ? "cpu_ms" : "gpu_ms";
}

/* The JSON file at path (at most 1 MiB), parsed into a. */
static int
load_json(arena *a, const char *opt, const char *path, struct json_value **v)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return err_fail(FAUST_EXIT_IO, "%s %s: %s", opt, path, strerror(errno));
	enum { JSON_FILE_MAX = 1 << 20 };
	char *text = arena_push(a, char, JSON_FILE_MAX);
	size_t len = fread(text, 1, JSON_FILE_MAX, f);
	fclose(f);
	if (len == JSON_FILE_MAX)
		return err_input(path, 1, "more than %d bytes", JSON_FILE_MAX);
	return json_parse(a, path, text, len, v);
}

/* The configs of a --timing or accuracy JSON, after checking it is of
 * this sweep's scene and size (and frames and seeds, where given). */
static int
json_sweep(const struct cli *c, const char *path, const struct json_value *v, uint32_t frames, uint32_t seeds,
	   const struct json_value **list)
{
	const char *scene = NULL;
	double w = 0, h = 0, f = 0, sd = 0;
	int line = v ? v->line : 1; /* json_parse gave one (the analyzer does not know) */
	*list = v ? json_get(v, "configs") : NULL;
	if (!json_get_string(v, "scene", &scene) || !json_get_number(v, "width", &w) || !json_get_number(v, "height", &h) ||
	    !json_get_number(v, "frames", &f) || !*list || (*list)->type != JSON_ARRAY)
		return err_input(path, line, "not a faust accuracy file (scene, width, height, frames, configs)");
	const char *want = c->scene ? c->scene : "builtin:cornell";
	if (strcmp(scene, want) != 0 || w != c->render.width || h != c->render.height)
		return err_input(path, line, "it is %s at %gx%g, the sweep is %s at %ux%u", scene, w, h, want,
				 c->render.width, c->render.height);
	if (seeds && (!json_get_number(v, "seeds", &sd) || sd != seeds || f != frames))
		return err_input(path, line, "%g frames x %g seeds, the sweep %u x %u", f, sd, frames, seeds);
	return 0;
}

/* The element of list labelled q's label, or an error naming it. */
static int
json_config(const char *path, const struct json_value *list, const struct config *q, const char *what,
	    const struct json_value **e)
{
	const char *label = NULL;
	for (*e = list->child; *e; *e = (*e)->next)
		if (json_get_string(*e, "label", &label) && strcmp(label, q->label) == 0)
			return 0;
	return err_input(path, list->line, "no %s for '%s' (run it with this grid)", what, q->label);
}

/* key and key_ci95 into iv (NaN where null: an interval of one) */
static void
json_interval_get(const struct json_value *e, const char *key, struct metrics_interval *iv)
{
	char k2[48];
	snprintf(k2, sizeof(k2), "%s_ci95", key);
	const struct json_value *ci = json_get(e, k2);
	double mean = NAN;
	json_get_number(e, key, &mean);
	bool two = ci && ci->type == JSON_ARRAY && ci->count == 2;
	double lo = two && ci->child->type == JSON_NUMBER ? ci->child->num : NAN;
	double hi = two && ci->child->next->type == JSON_NUMBER ? ci->child->next->num : NAN;
	*iv = (struct metrics_interval){mean, (hi - lo) / 2, lo, hi, 0};
}

/* k's times from a --timing run's JSON: the same scene and size, and a
 * time for every label of this grid */
static int
read_times(arena *a, const struct cli *c, struct config *k, uint32_t n, uint32_t *rounds)
{
	struct json_value *v = NULL;
	const struct json_value *list = NULL, *e = NULL;
	TRY(load_json(a, "--times", c->acc_times, &v));
	TRY(json_sweep(c, c->acc_times, v, 0, 0, &list));
	double r = 0;
	json_get_number(v, "rounds", &r);
	*rounds = (uint32_t)r;
	for (uint32_t i = 0; i < n; i++) {
		TRY(json_config(c->acc_times, list, &k[i], "time", &e));
		double timed = 0;
		json_interval_get(e, cost_key(c), &k[i].t);
		json_get_number(e, "timed_frames", &timed);
		k[i].ms = k[i].t.mean;
		k[i].timed = (uint32_t)timed;
		if (!isfinite(k[i].ms))
			return err_input(c->acc_times, e->line, "'%s' has no time", k[i].label);
	}
	return 0;
}

/* k's errors from an earlier sweep's accuracy.json (--errors): the same
 * scene, size, frames and seeds; what write_json wrote, read back */

/* The fields accuracy.json and timing.json share: what ran, where, when. */
static void
write_json_run(struct json_writer *w, const struct cli *c, const struct gpu *g, uint32_t frames, const char *date)
{
	json_kv_string(w, "scene", c->scene ? c->scene : "builtin:cornell");
	json_kv_uint(w, "width", c->render.width);
	json_kv_uint(w, "height", c->render.height);
	json_kv_uint(w, "frames", frames);
	json_kv_uint(w, "warmup_frames", ACCURACY_WARMUP);
	json_kv_string(w, "device", g->props.deviceName);
	json_kv_string(w, "date", date);
}
static int
read_errors(arena *a, const struct cli *c, uint32_t frames, uint32_t seeds, struct config *k, uint32_t n)
{
	static const char *const keys[M_COUNT] = {"mse", "relmse", "ssim", "ssim_tonemapped", "brightness"};
	struct json_value *v = NULL;
	const struct json_value *list = NULL, *e = NULL;
	TRY(load_json(a, "--errors", c->acc_errors, &v));
	TRY(json_sweep(c, c->acc_errors, v, frames, seeds, &list));
	for (uint32_t i = 0; i < n; i++) {
		struct config *q = &k[i];
		TRY(json_config(c->acc_errors, list, q, "errors", &e));
		struct metrics_interval r;
		json_interval_get(e, "rmse", &r);
		q->rmse = r.mean, q->rmse_lo = r.lo, q->rmse_hi = r.hi;
		for (uint32_t m = 0; m < M_COUNT; m++)
			json_interval_get(e, keys[m], &q->iv[m]);
		double timed = 0;
		json_interval_get(e, cost_key(c), &q->t);
		q->ms = q->t.mean;
		json_get_number(e, "timed_frames", &timed);
		q->timed = (uint32_t)timed;
		json_get_number(e, "bias_rmse", &q->bias_rmse);
		json_get_number(e, "noise_rmse", &q->noise_rmse);
		const struct json_value *tiles = json_get(e, "tile_brightness");
		const struct json_value *per = json_get(e, "rmse_per_frame");
		if (!isfinite(q->rmse) || !tiles || tiles->type != JSON_ARRAY || tiles->count != TILES || !per ||
		    per->type != JSON_ARRAY || per->count != frames)
			return err_input(c->acc_errors, e->line, "'%s': no RMSE, %d tiles or %u frames' RMSE", q->label, TILES,
					 frames);
		q->tile_lo = INFINITY, q->tile_hi = -INFINITY;
		const struct json_value *t = tiles->child;
		for (uint32_t j = 0; j < TILES; j++, t = t->next) {
			q->tile_iv[j].mean = t->type == JSON_NUMBER ? t->num : NAN;
			q->tile_lo = fmin(q->tile_lo, q->tile_iv[j].mean);
			q->tile_hi = fmax(q->tile_hi, q->tile_iv[j].mean);
		}
		q->mse_frame = arena_push(a, double, frames);
		t = per->child;
		for (uint32_t f = 0; f < frames; f++, t = t->next)
			q->mse_frame[f] = t->type == JSON_NUMBER ? t->num * t->num : NAN;
	}
	return 0;
}

/* >>reference: --ref, or DIR/reference.pfm cached, or rendered now */
/* Whether pfm's JSON sidecar says it is the reference this sweep needs:
 * the same scene, frame 0, the sweep's size, the reference's bounces and
 * at least --ref-spp samples. A sidecar that is not strict JSON is reported and ignored. */
static bool
sidecar_matches(arena *a, const char *pfm, const char *scene_name, const struct render_options *o,
		uint32_t bounces, uint32_t min_spp)
{
	struct render_options ro = *o;
	ro.bounces = bounces;
	bool match = reference_fits(a, pfm, scene_name, 0, &ro, min_spp);
	if (!match)
		fprintf(stderr, "faust: accuracy: %s is not the reference for %s at %ux%u, %u bounces: rendering it again\n",
			pfm, scene_name, o->width, o->height, bounces);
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
		/* --ref-bounces, else max(32, the sweep's): truncation is part of the error */
		uint32_t ref_bounces = c->acc_ref_bounces ? c->acc_ref_bounces
				       : max_bounces > PT_DEFAULT_BOUNCES ? max_bounces
									  : PT_DEFAULT_BOUNCES;
		if (ref_bounces < max_bounces)
			return err_fail(FAUST_EXIT_USAGE, "--ref-bounces %u: below the sweep's %u bounces", ref_bounces,
					max_bounces);
		bool cached = stat(path, &sb) == 0 &&
			      sidecar_matches(&m->permanent, path, scene_name, &c->render, ref_bounces, c->acc_ref_spp);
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
			o.seed = c->render.seed ^ 0x9e3779b9u; /* samples independent of the sweep's seeds */
			/* unbiased, and at 32 bounces several times cheaper a sample */
			o.russian_roulette = true;
			struct reference_options ro = {scene_name, 0, c->acc_ref_spp, path, isatty(STDERR_FILENO) != 0};
			fprintf(stderr, "faust: accuracy: rendering the reference %s (%u spp, %u bounces, nee, russian roulette)\n",
				path, ro.spp, o.bounces);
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

/* j dominates i when it is no worse in both RMSE and time (their means)
 * and clearly better in one (its 95% interval entirely below i's): a
 * difference the intervals cannot tell apart removes nothing, and a time
 * measured with a wide interval removes nothing it is not faster than. A
 * time without an interval (one seed or round) counts as its value alone.
 * The front is what nothing dominates. */
static bool
time_bounds(const struct config *q, double *lo, double *hi)
{
	bool ok = isfinite(q->t.half);
	*lo = ok ? q->t.lo : q->ms;
	*hi = ok ? q->t.hi : q->ms;
	return isfinite(q->ms);
}

static void
mark_pareto(struct config *k, uint32_t n)
{
	for (uint32_t i = 0; i < n; i++) {
		double ilo, ihi;
		k[i].pareto = time_bounds(&k[i], &ilo, &ihi) && isfinite(k[i].rmse);
		for (uint32_t j = 0; j < n && k[i].pareto; j++) {
			double jlo, jhi;
			if (j == i || !time_bounds(&k[j], &jlo, &jhi) || !isfinite(k[j].rmse))
				continue;
			bool no_worse = k[j].rmse <= k[i].rmse && k[j].ms <= k[i].ms;
			bool clearly = k[j].rmse_hi < k[i].rmse_lo || jhi < ilo;
			if (no_worse && clearly)
				k[i].pareto = false;
		}
	}
}

static void
csv_value(FILE *f, const struct dim *d, double v)
{
	if (d->names)
		fprintf(f, "%s", d->names[(uint32_t)v]);
	else
		fprintf(f, "%.3g", v);
}

static int
write_csv(const char *dir, const struct cli *c, const struct config *k, uint32_t n, uint32_t frames, uint32_t seeds)
{
	struct outfile of;
	TRY(open_out(dir, "accuracy.csv", &of));
	FILE *f = of.fp;
	fprintf(f, "label");
	for (uint32_t d = 0; d < D_COUNT; d++)
		fprintf(f, ",%s", dims[d].column);
	fprintf(f, ",frames,seeds,%s,%s_lo,%s_hi,timed_frames,rmse,", cost_key(c), cost_key(c), cost_key(c));
	fprintf(f, "rmse_lo,rmse_hi,relmse,relmse_lo,relmse_hi,ssim,ssim_lo,ssim_hi,"
		   "ssim_tonemapped,ssim_tonemapped_lo,ssim_tonemapped_hi,brightness,brightness_lo,brightness_hi,"
		   "tile_brightness_min,tile_brightness_max,bias_rmse,noise_rmse,pareto\n");
	for (uint32_t i = 0; i < n; i++) {
		const struct config *q = &k[i];
		fprintf(f, "%s", q->label);
		for (uint32_t d = 0; d < D_COUNT; d++) {
			fputc(',', f);
			csv_value(f, &dims[d], q->v[d]);
		}
		fprintf(f, ",%u,%u,%.4f,%.4f,%.4f,%u,%.6g,%.6g,%.6g", frames, seeds, q->ms, q->t.lo, q->t.hi, q->timed, q->rmse,
			q->rmse_lo, q->rmse_hi);
		for (uint32_t m = M_RELMSE; m < M_COUNT; m++)
			fprintf(f, ",%.6g,%.6g,%.6g", q->iv[m].mean, q->iv[m].lo, q->iv[m].hi);
		fprintf(f, ",%.6g,%.6g,%.6g,%.6g,%d\n", q->tile_lo, q->tile_hi, q->bias_rmse, q->noise_rmse, q->pareto);
	}
	return outfile_commit(&of);
}

static void
json_interval(struct json_writer *w, const char *key, double mean, double lo, double hi)
{
	json_kv_double(w, key, mean, "%.6g");
	char k2[48];
	snprintf(k2, sizeof(k2), "%s_ci95", key);
	json_key(w, k2);
	json_array(w, 0);
	json_double(w, lo, "%.6g");
	json_double(w, hi, "%.6g");
	json_end(w);
}

static int
write_json(const char *dir, const struct cli *c, const struct gpu *g, const struct config *k, uint32_t n,
	   uint32_t frames, uint32_t seeds, const char *date)
{
	static const char *const keys[M_COUNT] = {"mse", "relmse", "ssim", "ssim_tonemapped", "brightness"};
	struct outfile of;
	TRY(open_out(dir, "accuracy.json", &of));
	struct json_writer w;
	json_init(&w, of.fp);
	json_object(&w, 0);
	write_json_run(&w, c, g, frames, date);
	json_kv_uint(&w, "seeds", seeds);
	json_kv_uint(&w, "tiles_x", ACCURACY_TILES_X);
	json_kv_uint(&w, "tiles_y", ACCURACY_TILES_Y);
	json_key(&w, "configs");
	json_array(&w, JSON_LINES);
	for (uint32_t i = 0; i < n; i++) {
		const struct config *q = &k[i];
		json_object(&w, 0);
		json_kv_string(&w, "label", q->label);
		for (uint32_t d = 0; d < D_COUNT; d++) {
			if (dims[d].names)
				json_kv_string(&w, dims[d].column, dims[d].names[(uint32_t)q->v[d]]);
			else if (dims[d].type == F_BOOL)
				json_kv_bool(&w, dims[d].column, q->v[d] != 0);
			else
				json_kv_double(&w, dims[d].column, q->v[d], "%.3g");
		}
		json_interval(&w, cost_key(c), q->ms, q->t.lo, q->t.hi);
		json_kv_uint(&w, "timed_frames", q->timed);
		json_interval(&w, "rmse", q->rmse, q->rmse_lo, q->rmse_hi);
		for (uint32_t m = M_MSE; m < M_COUNT; m++)
			json_interval(&w, keys[m], q->iv[m].mean, q->iv[m].lo, q->iv[m].hi);
		json_key(&w, "tile_brightness");
		json_array(&w, 0);
		for (uint32_t t = 0; t < TILES; t++)
			json_double(&w, q->tile_iv[t].mean, "%.4g");
		json_end(&w);
		json_kv_double(&w, "bias_rmse", q->bias_rmse, "%.6g");
		json_kv_double(&w, "noise_rmse", q->noise_rmse, "%.6g");
		json_kv_bool(&w, "pareto", q->pareto);
		json_key(&w, "rmse_per_frame");
		json_array(&w, 0);
		for (uint32_t fr = 0; fr < frames; fr++)
			json_double(&w, sqrt(q->mse_frame[fr]), "%.6g");
		json_end(&w);
		json_end(&w);
	}
	json_finish(&w);
	return outfile_commit(&of);
}

static int
write_timing(const char *dir, const struct cli *c, const struct gpu *g, const struct config *k, uint32_t n,
	     uint32_t frames, const char *date)
{
	struct outfile of;
	TRY(open_out(dir, "timing.json", &of));
	struct json_writer w;
	json_init(&w, of.fp);
	json_object(&w, 0);
	write_json_run(&w, c, g, frames, date);
	json_kv_uint(&w, "rounds", c->bench_rounds);
	json_key(&w, "configs");
	json_array(&w, JSON_LINES);
	for (uint32_t i = 0; i < n; i++) {
		json_object(&w, 0);
		json_kv_string(&w, "label", k[i].label);
		json_interval(&w, "gpu_ms", k[i].ms, k[i].t.lo, k[i].t.hi);
		json_interval(&w, "cpu_ms", k[i].cpu.mean, k[i].cpu.lo, k[i].cpu.hi);
		json_kv_uint(&w, "timed_frames", k[i].timed);
		json_kv_doubles(&w, "round_ms", k[i].round_ms, c->bench_rounds, "%.4f");
		json_kv_doubles(&w, "round_cpu_ms", k[i].round_cpu, c->bench_rounds, "%.4f");
		json_end(&w);
	}
	json_end(&w);
	json_finish(&w);
	return outfile_commit(&of);
}

static int
write_md(const char *dir, const struct cli *c, const struct gpu *g, const struct config *k, uint32_t n,
	 uint32_t frames, uint32_t seeds, const char *date, const char *time_note)
{
	struct outfile of;
	TRY(open_out(dir, "accuracy.md", &of));
	FILE *f = of.fp;
	fprintf(f, "# faust accuracy: %s, %ux%u, %u frames, %u seeds, %s, %s\n\n", c->scene ? c->scene : "builtin:cornell",
		c->render.width, c->render.height, frames, seeds, g->props.deviceName, date);
	fprintf(f, "| configuration | pixel filter | TAA | %s ms/frame | RMSE | relMSE | SSIM | SSIM tonemapped | "
		   "brightness | tiles | bias RMSE | noise RMSE | Pareto |\n"
		   "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | :---: |\n",
		cost_name(c));
	for (uint32_t i = 0; i < n; i++) {
		const struct config *q = &k[i];
		fprintf(f, "| %s | %s | %s | %.2f ± %.2g | %.4g ± %.2g | %.4g ± %.2g | %.4f ± %.2g | %.4f ± %.2g | %.3f ± %.3f | "
			   "%.2f-%.2f | %.3g | %.3g | %s |\n",
			q->label, settings_pixel_filter_names[(uint32_t)q->v[D_FILTER]],
			q->mode != SVGF_MODE_RAW && q->v[D_TAA] == TAA_ON ? "on" : "off", q->ms, q->t.half, q->rmse,
			(q->rmse_hi - q->rmse_lo) / 2, q->iv[M_RELMSE].mean, q->iv[M_RELMSE].half, q->iv[M_SSIM].mean,
			q->iv[M_SSIM].half, q->iv[M_SSIM_TM].mean, q->iv[M_SSIM_TM].half, q->iv[M_BRIGHT].mean,
			q->iv[M_BRIGHT].half, q->tile_lo, q->tile_hi, q->bias_rmse, q->noise_rmse, q->pareto ? "yes" : "");
	}
	fprintf(f, "\nMeans over %u seeds, ± the 95%% interval's half-width (RMSE: the root of the MSE's interval). "
		   "Brightness: mean luminance over the reference's; tiles: the darkest and brightest of %dx%d tiles. "
		   "Bias and noise RMSE: the error of the seeds' mean image and the seeds' spread about it. "
		   "Raw renders one frame a seed (no history: every frame is alike). %s. "
		   "Pareto: nothing is no worse in both RMSE and time and clearly better (95%% intervals apart) in one.\n",
		seeds, ACCURACY_TILES_X, ACCURACY_TILES_Y, time_note);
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
write_scatter(const char *dir, const struct cli *c, const struct config *k, uint32_t n, uint32_t frames, uint32_t seeds)
{
	struct outfile of;
	TRY(open_out(dir, "accuracy.svg", &of));
	FILE *f = of.fp;
	double xl = INFINITY, xh = -INFINITY, yl = INFINITY, yh = -INFINITY;
	for (uint32_t i = 0; i < n; i++) {
		if (!isfinite(k[i].ms) || !isfinite(k[i].rmse))
			continue;
		double tl, th;
		time_bounds(&k[i], &tl, &th);
		xl = fmin(xl, tl > 0 ? tl : k[i].ms), xh = fmax(xh, th);
		yl = fmin(yl, k[i].rmse_lo > 0 ? k[i].rmse_lo : k[i].rmse), yh = fmax(yh, k[i].rmse_hi);
	}
	if (!(xl <= xh)) {
		xl = yl = 1;
		xh = yh = 10;
	}
	struct axis ax, ay;
	ax_fit(&ax, xl, xh, true, ML, SVG_W - MR);
	ax_fit(&ay, yl, yh, true, SVG_H - MB, MT);
	char title[160];
	snprintf(title, sizeof(title),
		 "RMSE after %u frames (mean of %u seeds) vs %s ms per frame, 95%% intervals (Pareto front in red)", frames,
		 seeds, cost_name(c));
	char xlabel[48];
	snprintf(xlabel, sizeof(xlabel), "%s ms per frame (log)", cost_name(c));
	svg_axes(f, &ax, &ay, xlabel, "RMSE vs reference (log)", title);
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
		const char *col = k[i].pareto ? "#c00" : "#666";
		double px = ax_map(&ax, k[i].ms), py = ax_map(&ay, k[i].rmse);
		/* the error bar: the 95% interval, capped */
		double y0 = ax_map(&ay, k[i].rmse_lo > 0 ? k[i].rmse_lo : k[i].rmse), y1 = ax_map(&ay, k[i].rmse_hi);
		fprintf(f, "<path d=\"M%.1f %.1fV%.1fM%.1f %.1fh6M%.1f %.1fh6\" stroke=\"%s\" fill=\"none\"/>\n", px, y0, y1,
			px - 3, y0, px - 3, y1, col);
		/* and the time's */
		double tl, th;
		time_bounds(&k[i], &tl, &th);
		double x0 = ax_map(&ax, tl > 0 ? tl : k[i].ms), x1 = ax_map(&ax, th);
		fprintf(f, "<path d=\"M%.1f %.1fH%.1fM%.1f %.1fv6M%.1f %.1fv6\" stroke=\"%s\" fill=\"none\"/>\n", x0, py, x1,
			x0, py - 3, x1, py - 3, col);
		if (k[i].pareto)
			fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4\" fill=\"#c00\"/>\n<text x=\"%.1f\" y=\"%.1f\" "
				   "fill=\"#c00\">%s</text>\n",
				px, py, px + 6, py - 4, k[i].label);
		else
			fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3.5\" fill=\"white\" stroke=\"#666\"><title>%s</title></circle>\n",
				px, py, k[i].label);
	}
	fprintf(f, "</svg>\n");
	return outfile_commit(&of);
}

static int
write_recovery(const char *dir, const struct config *k, uint32_t n, uint32_t frames, uint32_t seeds)
{
	static const char *const palette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
					      "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
	struct outfile of;
	TRY(open_out(dir, "recovery.svg", &of));
	FILE *f = of.fp;
	double yl = INFINITY, yh = -INFINITY;
	for (uint32_t i = 0; i < n; i++)
		for (uint32_t fr = 0; fr < frames; fr++)
			if (isfinite(k[i].mse_frame[fr]) && k[i].mse_frame[fr] > 0) {
				yl = fmin(yl, sqrt(k[i].mse_frame[fr]));
				yh = fmax(yh, sqrt(k[i].mse_frame[fr]));
			}
	if (!(yl <= yh))
		yl = 1, yh = 10;
	struct axis ax, ay;
	ax_fit(&ax, 0, frames > 1 ? frames - 1 : 1, false, ML, SVG_W - MR);
	ax_fit(&ay, yl, yh, true, SVG_H - MB, MT);
	char title[128];
	snprintf(title, sizeof(title), "Recovery after a camera cut: RMSE per frame (root of the mean MSE of %u seeds)",
		 seeds);
	svg_axes(f, &ax, &ay, "frames since the cut (history reset at frame 0)", "RMSE vs reference (log)", title);
	for (uint32_t i = 0; i < n; i++) {
		const char *col = palette[i % ARRAY_SIZE(palette)];
		fprintf(f, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\" points=\"", col);
		for (uint32_t fr = 0; fr < frames; fr++)
			if (isfinite(k[i].mse_frame[fr]) && k[i].mse_frame[fr] > 0)
				fprintf(f, "%.1f,%.1f ", ax_map(&ax, fr), ax_map(&ay, sqrt(k[i].mse_frame[fr])));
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

/* >>grid: every combination of the lists, per mode; dimensions a mode does
 * not use take their unused value */
static int
build_grid(const struct cli *c, uint32_t auto_kernel, struct config *k, uint32_t *count, uint32_t *max_bounces)
{
	struct list l[D_COUNT];
	for (uint32_t d = 0; d < D_COUNT; d++)
		TRY(parse_list(dims[d].opt, *(const char *const *)(const void *)((const char *)c + dims[d].list),
			       dims[d].names, dims[d].lo, dims[d].hi, &l[d]));
	/* svgf runs every pair of the two lists: a tap past an iteration count
	 * is refused, as the settings table refuses one (never clamped) */
	for (uint32_t a = 0; a < l[D_MODE].n; a++)
		for (uint32_t i = 0; l[D_MODE].v[a] == SVGF_MODE_SVGF && i < l[D_ITERS].n; i++)
			for (uint32_t t = 0; t < l[D_TAP].n; t++)
				if (l[D_TAP].v[t] > l[D_ITERS].v[i])
					return err_fail(FAUST_EXIT_USAGE,
							"--history-tap %g must be at most --iterations %g (svgf runs every pair)",
							l[D_TAP].v[t], l[D_ITERS].v[i]);
	uint32_t n = 0;
	*max_bounces = 0;
	for (uint32_t a = 0; a < l[D_MODE].n; a++) {
		struct config proto = {.mode = (uint32_t)l[D_MODE].v[a]};
		uint32_t at[D_COUNT] = {0}, turns[D_COUNT];
		for (uint32_t d = 0; d < D_COUNT; d++)
			turns[d] = d == D_MODE || !uses(&proto, d) ? 1 : l[d].n;
		for (;;) {
			if (n == ACCURACY_MAX_CONFIGS)
				return err_fail(FAUST_EXIT_USAGE, "accuracy: more than %d configurations", ACCURACY_MAX_CONFIGS);
			struct config *q = &k[n++];
			*q = proto;
			for (uint32_t d = 0; d < D_COUNT; d++)
				q->v[d] = d == D_MODE ? proto.mode
					  : uses(q, d) || isnan(dims[d].unused) ? l[d].v[at[d]]
										: dims[d].unused;
			if (q->v[D_BOUNCES] > *max_bounces)
				*max_bounces = (uint32_t)q->v[D_BOUNCES];
			/* auto is the device's kernel, and the label names a kernel
			 * only where it is another (as labels name what is not the
			 * default) */
			double kernel = q->v[D_KERNEL] == SVGF_KERNEL_AUTO ? auto_kernel : q->v[D_KERNEL];
			q->v[D_KERNEL] = kernel == auto_kernel ? SVGF_KERNEL_AUTO : kernel;
			config_label(q);
			q->v[D_KERNEL] = kernel;
			uint32_t d = D_COUNT;
			while (d-- > 0 && ++at[d] == turns[d])
				at[d] = 0;
			if (d == UINT32_MAX)
				break; /* every digit wrapped */
		}
	}
	*count = n;
	return 0;
}

/* Every configuration's errors against the reference (rendered or cached
 * first); with --times, the times read before are kept. */
static int
measure_errors(struct cli *c, struct mem *m, struct gpu *g, const struct scene *s, uint32_t frames, uint32_t seeds,
	       uint32_t max_b, struct config *k, uint32_t n)
{
	float *ref = NULL;
	TRY(get_reference(c, m, g, s, max_b, &ref));
	size_t px = (size_t)c->render.width * c->render.height;
	float *ref_tm = arena_push(&m->permanent, float, px * 3);
	metrics_tonemap(ref, ref_tm, px * 3);
	struct target tg = {ref, ref_tm, 0, {0}};
	metrics_tile_luminance(ref, c->render.width, c->render.height, 1, 1, &tg.ref_mean);
	metrics_tile_luminance(ref, c->render.width, c->render.height, ACCURACY_TILES_X, ACCURACY_TILES_Y, tg.ref_tile);
	for (uint32_t i = 0; i < n; i++) {
		struct config keep = k[i];
		int st = run_config(m, g, s, &c->render, frames, seeds, &tg, &k[i]);
		if (c->acc_times) {
			k[i].ms = keep.ms, k[i].t = keep.t, k[i].timed = keep.timed;
		}
		if (st == FAUST_EXIT_STOPPED)
			fprintf(stderr, "faust: accuracy: stopped by %s in configuration %u of %u; no table written\n",
				sig_name(sig_stop()), i + 1, n);
		TRY(st);
		fprintf(stderr,
			"faust: accuracy [%u/%u] %-32s %8.2f ms  RMSE %.4g [%.4g, %.4g]  SSIM %.4f  brightness %.3f  bias %.3g "
			"noise %.3g\n",
			i + 1, n, k[i].label, k[i].ms, k[i].rmse, k[i].rmse_lo, k[i].rmse_hi, k[i].iv[M_SSIM].mean,
			k[i].iv[M_BRIGHT].mean, k[i].bias_rmse, k[i].noise_rmse);
	}
	return 0;
}

int
accuracy_run(struct cli *c, struct mem *m, struct gpu *g)
{
	if (!cli_given(c, "--out"))
		c->out = "accuracy";
	if (c->lag)
		return lag_run(c, m, g); /* >>lag scenario */
	uint32_t frames = c->frames ? c->frames : ACCURACY_DEFAULT_FRAMES;
	uint32_t seeds = c->acc_seeds;
	if (seeds > ACCURACY_MAX_SEEDS)
		return err_fail(FAUST_EXIT_USAGE, "--seeds %u: at most %d", seeds, ACCURACY_MAX_SEEDS);
	struct config *k = arena_push(&m->permanent, struct config, ACCURACY_MAX_CONFIGS);
	uint32_t n = 0, max_b = 0;
	TRY(build_grid(c, svgf_kernel_auto(g->props.deviceType), k, &n, &max_b));
	bool filtered = false;
	for (uint32_t i = 0; i < n; i++)
		filtered = filtered || k[i].mode != SVGF_MODE_RAW;
	if (filtered && (uint64_t)frames * seeds <= ACCURACY_WARMUP)
		fprintf(stderr,
			"faust: accuracy: warning: --frames %u x --seeds %u leaves no timed frame after the %d warm-up "
			"frames: GPU ms will be NaN\n",
			frames, seeds, ACCURACY_WARMUP);
	if (mkdir(c->out, 0755) != 0 && errno != EEXIST)
		return err_fail(FAUST_EXIT_IO, "%s: %s", c->out, strerror(errno));
	struct scene s;
	TRY(scene_open(&m->permanent, c->scene, &s));
	char date[32];
	time_t now = time(NULL);
	struct tm tm;
	gmtime_r(&now, &tm);
	strftime(date, sizeof(date), "%Y-%m-%dT%H:%M:%SZ", &tm);
	if (c->acc_timing) {
		TRY(time_grid(c, m, g, &s, frames, k, n));
		TRY(write_timing(c->out, c, g, k, n, frames, date));
		fprintf(stderr, "faust: accuracy: %u configurations timed in %u rounds; %s/timing.json\n", n, c->bench_rounds,
			c->out);
		return 0;
	}
	uint32_t time_rounds = 0;
	if (c->acc_cost == ACCURACY_COST_CPU && !c->acc_times)
		return err_fail(FAUST_EXIT_USAGE, "--cost cpu: the sweep's own frames are read back and measured on the "
						  "CPU, so they have no CPU time of their own: time the grid with --timing and "
						  "pass its --times");
	if (c->acc_errors)
		TRY(read_errors(&m->permanent, c, frames, seeds, k, n));
	if (c->acc_times)
		TRY(read_times(&m->permanent, c, k, n, &time_rounds));
	if (!c->acc_errors)
		TRY(measure_errors(c, m, g, &s, frames, seeds, max_b, k, n));
	mark_pareto(k, n);
	char time_note[320];
	if (c->acc_times)
		snprintf(time_note, sizeof(time_note),
			 "%s ms: from %s, a --timing run: the mean over %u alternating rounds (%s), ± the 95%% interval over "
			 "the rounds",
			 cost_name(c), c->acc_times, time_rounds,
			 c->acc_cost == ACCURACY_COST_CPU ? "the process's CPU time of a round's frames, every thread's"
							  : "each round's median of the per-pass timestamps' sum");
	else
		snprintf(time_note, sizeof(time_note),
			 "GPU ms: the mean of the seeds' medians over their timed frames (after %d warm-up frames), ± the 95%% "
			 "interval over the seeds",
			 ACCURACY_WARMUP);
	TRY(write_csv(c->out, c, k, n, frames, seeds));
	TRY(write_json(c->out, c, g, k, n, frames, seeds, date));
	TRY(write_md(c->out, c, g, k, n, frames, seeds, date, time_note));
	TRY(write_scatter(c->out, c, k, n, frames, seeds));
	TRY(write_recovery(c->out, k, n, frames, seeds));
	fprintf(stderr, "faust: accuracy: %u configurations x %u seeds; %s/accuracy.{csv,json,md,svg}, %s/recovery.svg\n",
		n, seeds, c->out, c->out);
	return 0;
}
