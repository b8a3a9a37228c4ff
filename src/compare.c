/* compare.c: modes side by side in one image (see compare.h). */
#include "compare.h"

#include "cli.h"
#include "err.h"
#include "image.h"
#include "label.h"
#include "renderer.h"
#include "scene.h"
#include "settings.h"
#include "sig.h"

#include <stdio.h>
#include <string.h>

#define COMPARE_MAX 8

static bool
ends_with(const char *s, const char *suffix)
{
	size_t n = strlen(s), k = strlen(suffix);
	return n >= k && strcmp(s + n - k, suffix) == 0;
}

/* "raw,svgf" into modes through --mode's own row: its names, its message */
static int
parse_modes(const char *list, uint32_t *modes, char names[][16], uint32_t *n)
{
	const struct setting *row = settings_find_option("--mode", strlen("--mode"), CLI_CMD_RENDER);
	*n = 0;
	for (const char *p = list; *p;) {
		const char *e = strchr(p, ',');
		size_t len = e ? (size_t)(e - p) : strlen(p);
		if (*n == COMPARE_MAX)
			return err_fail(FAUST_EXIT_USAGE, "--compare: at most %d modes", COMPARE_MAX);
		snprintf(names[*n], 16, "%.*s", (int)(len < 15 ? len : 15), p);
		struct cli scratch;
		char err[256];
		if (len >= 16 || settings_parse(row, names[*n], &scratch, NULL, err, sizeof(err)) != 0)
			return err_fail(FAUST_EXIT_USAGE, "--compare: '%.*s' is not one of raw, temporal, svgf", (int)len,
					p);
		modes[(*n)++] = scratch.render.mode;
		p = e ? e + 1 : p + len;
	}
	if (*n == 0)
		return err_fail(FAUST_EXIT_USAGE, "--compare: no mode given (e.g. raw,temporal,svgf)");
	return 0;
}

/* Renders frames frames in one mode and copies the result into panel i. */
static int
render_panel(struct cli *c, struct mem *m, struct gpu *g, const struct scene *s, uint32_t mode, uint8_t *ldr,
	     float *hdr, uint32_t stride_px, uint32_t x0, uint32_t y0)
{
	struct render_options o = c->render;
	o.mode = mode;
	struct renderer r;
	TRY(renderer_create(&r, g, m, s, &o));
	int st = 0;
	for (uint32_t f = 0; f < c->frames && st == 0; f++) {
		double t = (double)f * s->time_step;
		st = sig_stop() ? FAUST_EXIT_STOPPED : renderer_frame(&r, t, f == 0 ? t : t - s->time_step);
	}
	const uint8_t *l = NULL;
	const float *h = NULL;
	if (st == 0)
		st = renderer_read(&r, ldr ? &l : NULL, hdr ? &h : NULL);
	for (uint32_t y = 0; st == 0 && y < o.height; y++) {
		size_t dst = ((size_t)(y0 + y) * stride_px + x0) * 4, src = (size_t)y * o.width * 4;
		if (ldr && l)
			memcpy(ldr + dst, l + src, (size_t)o.width * 4);
		else if (hdr && h)
			memcpy(hdr + dst, h + src, (size_t)o.width * 4 * sizeof(float));
	}
	renderer_destroy(&r);
	return st;
}

int
compare_run(struct cli *c, struct mem *m, struct gpu *g)
{
	uint32_t modes[COMPARE_MAX], n;
	char names[COMPARE_MAX][16];
	TRY(parse_modes(c->compare, modes, names, &n));
	if (c->view || c->dump_dir || strchr(c->out, '%'))
		return err_fail(FAUST_EXIT_USAGE, "--compare writes one image: no --view, --dump or %%d in --out");
	bool pfm = ends_with(c->out, ".pfm");
	uint32_t w = c->render.width, h = c->render.height;
	uint32_t s = h >= 120 ? h / 120 : 1; /* label scale: readable at any size */
	uint32_t gap = 2 * s, bar = label_height(s) + 4 * s;
	uint32_t cw = n * w + (n - 1) * gap, ch = h + bar;
	arena_temp t = arena_temp_begin(&m->permanent);
	struct scene sc;
	int st = scene_open(&m->permanent, c->scene, &sc);
	uint8_t *ldr = NULL;
	float *hdr = NULL;
	if (st == 0 && pfm)
		hdr = arena_push(&m->permanent, float, (size_t)cw * ch * 4);
	else if (st == 0)
		ldr = arena_push(&m->permanent, uint8_t, (size_t)cw * ch * 4);
	if (ldr) /* black bars and gaps, opaque */
		for (size_t i = 0; i < (size_t)cw * ch; i++)
			memcpy(ldr + 4 * i, (const uint8_t[4]){0, 0, 0, 255}, 4);
	if (hdr)
		memset(hdr, 0, (size_t)cw * ch * 4 * sizeof(float));
	for (uint32_t i = 0; st == 0 && i < n; i++) {
		fprintf(stderr, "faust: compare: %s (%u of %u), %u frames\n", names[i], i + 1, n, c->frames);
		st = render_panel(c, m, g, &sc, modes[i], ldr, hdr, cw, i * (w + gap), bar);
		/* the label, white, centred in the bar above its panel */
		uint32_t lw = label_width(names[i], s);
		uint32_t lx = i * (w + gap) + (w > lw ? (w - lw) / 2 : 0), ly = 2 * s;
		for (uint32_t y = 0; st == 0 && y < label_height(s); y++)
			for (uint32_t x = 0; x < lw && lx + x < cw; x++) {
				if (!label_ink(names[i], s, x, y))
					continue;
				size_t p = ((size_t)(ly + y) * cw + lx + x) * 4;
				if (ldr)
					memset(ldr + p, 255, 3);
				else if (hdr)
					hdr[p] = hdr[p + 1] = hdr[p + 2] = 1.0f;
			}
	}
	if (st == 0)
		st = pfm ? image_write_pfm(c->out, hdr, cw, ch, 4, cw * 4)
			 : image_write_png(&m->driver, c->out, ldr, cw, ch, cw * 4);
	if (st == 0)
		fprintf(stderr, "faust: compare: wrote %s (%ux%u: %u panels of %ux%u)\n", c->out, cw, ch, n, w, h);
	if (st == FAUST_EXIT_STOPPED)
		fprintf(stderr, "faust: compare: stopped by %s; %s not written\n", sig_name(sig_stop()), c->out);
	arena_temp_end(t);
	return st;
}
