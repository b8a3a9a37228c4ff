/* reference.c: faust reference (see reference.h). */
#include "reference.h"

#include "clock.h"
#include "err.h"
#include "json.h"
#include "outfile.h"
#include "settings.h"
#include "sig.h"
#include "image.h"
#include "svgf.h"

#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>


/* The largest chunk that divides spp exactly, so the total is what was asked. */
static uint32_t
chunk_of(uint32_t spp)
{
	uint32_t c = REFERENCE_CHUNK_SPP;
	while (c > 1 && spp % c != 0)
		c /= 2;
	return c;
}

static int
write_sidecar(const char *pfm, const struct gpu *g, const struct render_options *o,
	      const struct reference_options *ro, double seconds)
{
	char path[1024];
	if ((size_t)snprintf(path, sizeof(path), "%s.json", pfm) >= sizeof(path))
		return err_fail(FAUST_EXIT_USAGE, "--out %s: path too long", pfm);
	struct outfile of;
	TRY(outfile_open(&of, path));
	FILE *f = of.fp;
	char date[32];
	time_t now = time(NULL);
	struct tm tm;
	gmtime_r(&now, &tm);
	strftime(date, sizeof(date), "%Y-%m-%dT%H:%M:%SZ", &tm);
	struct json_writer w;
	json_init(&w, f);
	json_object(&w, 0);
	json_kv_string(&w, "scene", ro->scene_name);
	json_kv_uint(&w, "frame", ro->frame);
	json_kv_uint(&w, "width", o->width);
	json_kv_uint(&w, "height", o->height);
	json_kv_uint(&w, "spp", ro->spp);
	json_kv_uint(&w, "bounces", o->bounces);
	json_kv_bool(&w, "nee", o->nee);
	json_kv_bool(&w, "russian_roulette", o->russian_roulette);
	json_kv_uint(&w, "seed", o->seed);
	json_kv_string(&w, "device", g->props.deviceName);
	json_kv_string(&w, "date", date);
	json_kv_string(&w, "pixel_filter", settings_pixel_filter_names[o->pixel_filter]);
	json_kv_double(&w, "seconds", seconds, "%.2f");
	json_finish(&w);
	return outfile_commit(&of);
}

bool
reference_fits(arena *a, const char *pfm, const char *scene_name, uint32_t frame, const struct render_options *o,
	       uint32_t min_spp)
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
	const char *scene = NULL, *filter = NULL;
	double fr = -1, w = 0, h = 0, b = 0, spp = 0;
	bool ok = n < SIDECAR_MAX && json_parse(a, path, text, n, &v) == 0;
	ok = ok && json_get_string(v, "scene", &scene) && json_get_number(v, "frame", &fr) &&
	     json_get_number(v, "width", &w) && json_get_number(v, "height", &h) &&
	     json_get_number(v, "bounces", &b) && json_get_number(v, "spp", &spp) &&
	     json_get_string(v, "pixel_filter", &filter);
	/* box-filtered: a reference from before the pixel filter has none (centres) */
	ok = ok && strcmp(scene, scene_name) == 0 && fr == frame && w == o->width && h == o->height &&
	     b == o->bounces && spp >= min_spp && strcmp(filter, "box") == 0;
	arena_temp_end(t);
	return ok;
}

int
reference_render(struct gpu *g, struct mem *m, const struct scene *s, const struct render_options *o,
		 const struct reference_options *ro)
{
	struct render_options ropt = *o;
	ropt.mode = SVGF_MODE_RAW;
	ropt.accumulate = true;
	ropt.spp = chunk_of(ro->spp);
	uint32_t frames = ro->spp / ropt.spp;
	ropt.time_end = (double)ro->frame * s->time_step;
	arena_temp t = arena_temp_begin(&m->permanent);
	struct renderer r;
	int st = renderer_create(&r, g, m, s, &ropt);
	if (st != 0) {
		arena_temp_end(t);
		return st;
	}
	double time = (double)ro->frame * s->time_step;
	double start = clock_now_s();
	for (uint32_t f = 0; f < frames && st == 0; f++) {
		st = renderer_frame(&r, time, time);
		if (f == 0) /* set up: the first frame measured too */
			mem_fit(m, renderer_frame_scratch(&r), 0);
		if (ro->progress && (f % 4 == 3 || f + 1 == frames)) {
			double el = clock_now_s() - start;
			double eta = el / (f + 1) * (frames - f - 1);
			uint32_t bar = 30 * (f + 1) / frames;
			fprintf(stderr, "\rreference [%.*s%*s] %u/%u spp  %.1f s  ETA %.1f s ", (int)bar,
				"##############################", (int)(30 - bar), "", (f + 1) * ropt.spp, ro->spp, el,
				eta);
		}
	}
	const float *hdr = NULL;
	if (st == 0)
		st = renderer_read(&r, NULL, &hdr);
	if (ro->progress)
		fputc('\n', stderr);
	if (st == FAUST_EXIT_STOPPED)
		fprintf(stderr, "faust: reference: stopped by %s after %u of %u spp; %s not written\n",
			sig_name(sig_stop()), r.accumulated * ropt.spp, ro->spp, ro->out);
	if (st == 0)
		st = image_write_pfm(ro->out, hdr, ropt.width, ropt.height, 4, ropt.width * 4);
	if (st == 0) {
		struct render_options side = ropt;
		st = write_sidecar(ro->out, g, &side, ro, clock_now_s() - start);
	}
	renderer_destroy(&r);
	arena_temp_end(t);
	return st;
}

int
reference_run(struct cli *c, struct mem *m, struct gpu *g)
{
	struct scene s;
	TRY(scene_open(&m->permanent, c->scene, &s));
	struct reference_options ro = {
		.scene_name = c->scene ? c->scene : "builtin:cornell",
		.frame = c->ref_frame,
		.spp = cli_given(c, "--spp") ? c->render.spp : REFERENCE_DEFAULT_SPP,
		.out = cli_given(c, "--out") ? c->out : "reference.pfm",
		.progress = isatty(STDERR_FILENO) != 0,
	};
	size_t n = strlen(ro.out);
	if (n < 4 || strcmp(ro.out + n - 4, ".pfm") != 0)
		return err_fail(FAUST_EXIT_USAGE, "--out %s: a reference is a .pfm file", ro.out);
	TRY(reference_render(g, m, &s, &c->render, &ro));
	fprintf(stderr, "faust: reference: %s (%ux%u, %u spp, %u bounces%s)\n", ro.out, c->render.width,
		c->render.height, ro.spp, c->render.bounces, c->render.nee ? ", nee" : "");
	return 0;
}
