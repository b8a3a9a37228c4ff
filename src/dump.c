/* dump.c: --view and --dump (see dump.h). */
#include "dump.h"

#include "err.h"
#include "image.h"
#include "pack.h"
#include "shared.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const char dump_view_help[] =
	"--view PNG mapping: motion 0.5 + (dx, dy) / 16 (+-8 px full scale); depth 1 - z / max z (sky black);\n"
	"  normal 0.5 + n / 2; id a colour per instance (sky black); albedo as is; variance sqrt(var) / its max;\n"
	"  history n / 32; iteration:K x / (1 + x); taa how far TAA's clip moved the history, relative (0..1).\n"
	"  PFM: the floats as they are.\n"
	"With --split-lighting, variance, history and iteration:K show the direct channel; --dump writes both\n"
	"  (the indirect channel's files end in _indirect).\n";

static const char *const view_names[] = {
	[DUMP_VIEW_MOTION] = "motion", [DUMP_VIEW_DEPTH] = "depth",       [DUMP_VIEW_NORMAL] = "normal",
	[DUMP_VIEW_ID] = "id",         [DUMP_VIEW_ALBEDO] = "albedo",     [DUMP_VIEW_VARIANCE] = "variance",
	[DUMP_VIEW_HISTORY] = "history", [DUMP_VIEW_ITERATION] = "iteration", [DUMP_VIEW_TAA] = "taa",
};

int
dump_prepare(struct dump *d, const char *view, const char *dir, struct render_options *o)
{
	memset(d, 0, sizeof(*d));
	d->dir = dir;
	if (view) {
		for (uint32_t i = 1; i < ARRAY_SIZE(view_names); i++) {
			size_t n = strlen(view_names[i]);
			if (strncmp(view, view_names[i], n) != 0)
				continue;
			if (i == DUMP_VIEW_ITERATION && view[n] == ':') {
				char *end;
				unsigned long k = strtoul(view + n + 1, &end, 10);
				if (*end == '\0' && k >= 1 && k <= SV_MAX_ITERATIONS) {
					d->view = i;
					d->iteration = (uint32_t)k;
				}
			} else if (view[n] == '\0' && i != DUMP_VIEW_ITERATION) {
				d->view = i;
			}
		}
		if (d->view == DUMP_VIEW_NONE)
			return err_fail(FAUST_EXIT_USAGE,
					"--view %s: one of motion, depth, normal, id, albedo, variance, history, "
					"iteration:K (K 1..%d), taa",
					view, SV_MAX_ITERATIONS);
	}
	if ((d->view || dir) && o->mode == SVGF_MODE_RAW)
		return err_fail(FAUST_EXIT_USAGE, "--view and --dump need --mode temporal or svgf");
	/* under --iterations auto, one of the fewest any device runs (svgf.h) */
	uint32_t last = o->iterations == SVGF_ITERATIONS_AUTO ? SVGF_ITERATIONS_FEWEST : o->iterations;
	if (d->view == DUMP_VIEW_ITERATION && (o->mode != SVGF_MODE_SVGF || d->iteration > last))
		return err_fail(FAUST_EXIT_USAGE, "--view iteration:%u needs --mode svgf and --iterations >= %u",
				d->iteration, d->iteration);
	if (d->view == DUMP_VIEW_TAA && !renderer_taa_enabled(o))
		return err_fail(FAUST_EXIT_USAGE, "--view taa needs the TAA pass: --taa on, or a --pixel-filter other than none");
	o->svgf_readback = d->view || dir;
	o->svgf_snap_iteration = d->view == DUMP_VIEW_ITERATION ? d->iteration : 0;
	return 0;
}

int
dump_read_image(struct renderer *r, uint32_t image, float *out)
{
	const float *p;
	TRY(renderer_read(r, NULL, NULL));
	TRY(svgf_read(&r->sv, r->g, &r->gm, r->cmd_pool, image, &p));
	size_t n = (size_t)r->o.width * r->o.height;
	const void *raw = p;
	const uint16_t *h = raw;
	const int16_t *sn = raw;
	const uint32_t *u32 = raw;
	const uint8_t *u8 = raw;
	for (size_t i = 0; i < n; i++) {
		float *o = &out[i * 4];
		switch (gpumem_get(&r->gm, image)->format) {
		case VK_FORMAT_R16G16B16A16_SFLOAT:
			for (size_t k = 0; k < 4; k++)
				o[k] = pack_half_to_float(h[i * 4 + k]);
			break;
		case VK_FORMAT_R32_SFLOAT:
			o[0] = p[i];
			o[1] = o[2] = o[3] = 0.0f;
			break;
		case VK_FORMAT_R16_SFLOAT:
			o[0] = pack_half_to_float(h[i]);
			o[1] = o[2] = o[3] = 0.0f;
			break;
		case VK_FORMAT_R32G32_SFLOAT:
			o[0] = p[i * 2];
			o[1] = p[i * 2 + 1];
			o[2] = o[3] = 0.0f;
			break;
		case VK_FORMAT_R16G16_SNORM: {
			const float e[2] = {pack_snorm16_to_float(sn[i * 2]), pack_snorm16_to_float(sn[i * 2 + 1])};
			pack_oct_decode(e, o);
			o[3] = 0.0f;
			break;
		}
		case VK_FORMAT_R16_UINT:
			o[0] = (float)h[i];
			o[1] = o[2] = o[3] = 0.0f;
			break;
		case VK_FORMAT_R32_UINT:
			o[0] = (float)u32[i];
			o[1] = o[2] = o[3] = 0.0f;
			break;
		case VK_FORMAT_R8G8B8A8_UNORM:
			for (size_t k = 0; k < 4; k++)
				o[k] = (float)u8[i * 4 + k] / 255.0f;
			break;
		default: /* rgba32f */
			memcpy(o, &p[i * 4], 4 * sizeof(float));
			break;
		}
	}
	return 0;
}

size_t
dump_host_bytes(const struct dump *d, uint32_t width, uint32_t height)
{
	return d->view != DUMP_VIEW_NONE || d->dir ? (size_t)width * height * DUMP_HOST_BYTES_PER_PIXEL : 0;
}

int
dump_read_gbuffer(struct renderer *r, float *dm, float *ni)
{
	const uint32_t s = GB_KEPT; /* the last frame's surface, kept after its temporal pass */
	size_t n = (size_t)r->o.width * r->o.height;
	arena_temp t = arena_temp_begin(&r->mem->permanent);
	float *a = arena_push(&r->mem->permanent, float, n * 4);
	/* the gradient from the G-buffer, the motion as the temporal pass derived it */
	int st = dump_read_image(r, r->gb.depth[s], dm);
	if (st == 0)
		st = dump_read_image(r, r->gb.gm, a);
	for (size_t i = 0; st == 0 && i < n; i++)
		dm[i * 4 + 1] = a[i * 4];
	if (st == 0)
		st = dump_read_image(r, r->sv.motion, a);
	for (size_t i = 0; st == 0 && i < n; i++)
		memcpy(&dm[i * 4 + 2], &a[i * 4], 2 * sizeof(float));
	if (st == 0)
		st = dump_read_image(r, r->gb.id[s], a);
	/* the normals decoded as the filter decodes them (pack.c is
	 * gbuffer_pack.glsl), 0 on the sky as the filter's load_geo gives;
	 * the id without its side (gb_id_pack) */
	if (st == 0)
		st = dump_read_image(r, r->gb.normal[s], ni);
	for (size_t i = 0; st == 0 && i < n; i++) {
		ni[i * 4 + 3] = (float)((uint32_t)a[i * 4] >> 1);
		if (a[i * 4] == 0.0f)
			memset(&ni[i * 4], 0, 3 * sizeof(float));
	}
	arena_temp_end(t);
	return st;
}

static uint32_t
last_slot(const struct renderer *r)
{
	return (uint32_t)((r->frame - 1) % FRAME_LAG);
}

int
dump_read_moments(struct renderer *r, uint32_t c, float *out)
{
	uint32_t s = last_slot(r);
	size_t n = (size_t)r->o.width * r->o.height;
	arena_temp t = arena_temp_begin(&r->mem->permanent);
	float *hist = arena_push(&r->mem->permanent, float, n * 4);
	int st = dump_read_image(r, r->sv.ch[c].mom[s], out);
	if (st == 0)
		st = dump_read_image(r, r->sv.ch[c].hist[s], hist);
	for (size_t i = 0; st == 0 && i < n; i++) {
		const float *h = &hist[i * 4];
		if (r->sv.mean_lum) { /* the variance alone: the mean is the colour's luminance (svgf_moments.glsl) */
			out[i * 4 + 1] = out[i * 4];
			out[i * 4] = 0.2126f * h[0] + 0.7152f * h[1] + 0.0722f * h[2];
		}
		out[i * 4 + 2] = h[3];
	}
	arena_temp_end(t);
	return st;
}

/* out = channels (c0, c1, c2) of in; -1 gives 0 */
static void
pick(const float *in, float *out, size_t n, int c0, int c1, int c2)
{
	const int c[3] = {c0, c1, c2};
	for (size_t i = 0; i < n; i++)
		for (int k = 0; k < 3; k++)
			out[i * 3 + (size_t)k] = c[k] < 0 ? 0.0f : in[i * 4 + (size_t)c[k]];
}

struct dump_buffer {
	const char *name, *meaning, *units;
	int c[3];
	bool per_channel; /* --split-lighting: one per channel (svgf.h) */
};

enum { DB_INPUT, DB_DEPTH, DB_MOTION, DB_NORMAL, DB_ID, DB_ALBEDO, DB_EMISSION, DB_MOMENTS, DB_HISTORY, DB_FILTERED, DB_TAA_HISTORY, DB_TAA_CLIP, DB_OUTPUT, DB_N };

static const struct dump_buffer buffers[DB_N] = {
	[DB_INPUT] = {"input", "path tracer output, demodulated: (radiance - emission) / albedo", "radiance / albedo", {0, 1, 2}, true},
	[DB_DEPTH] = {"depth", "linear view depth, its screen gradient fwidth, 0", "scene units, scene units per pixel", {0, 1, -1}},
	[DB_MOTION] = {"motion", "offset to the surface point's previous-frame position (x right, y down), 0", "pixels", {2, 3, -1}},
	[DB_NORMAL] = {"normal", "world shading normal", "unit vector", {0, 1, 2}},
	[DB_ID] = {"id", "instance id + 1 (0 = sky), in all three channels", "integer", {3, 3, 3}},
	[DB_ALBEDO] = {"albedo", "albedo of the visible surface (demodulation): its instance's material", "reflectance", {0, 1, 2}},
	[DB_EMISSION] = {"emission", "front-side emission of the visible surface: its instance's material", "radiance", {0, 1, 2}},
	[DB_MOMENTS] = {"moments", "temporal mean luminance, luminance variance, history length", "luminance, luminance^2, frames", {0, 1, 2}, true},
	[DB_HISTORY] = {"colour_history", "colour history this frame leaves for the next", "radiance / albedo", {0, 1, 2}, true},
	[DB_FILTERED] = {"filtered", "filter output before remodulation (rgb); variance dropped", "radiance / albedo", {0, 1, 2}, true},
	[DB_TAA_HISTORY] = {"taa_history", "TAA: the antialiased colour this frame leaves for the next", "radiance", {0, 1, 2}},
	[DB_TAA_CLIP] = {"taa_clip", "TAA: how far the clip moved the history (YCoCg distance / luminance, at most 1)", "ratio", {3, 3, 3}},
	[DB_OUTPUT] = {"output", "remodulated result: albedo * filtered + emission (split: albedo * (direct + indirect) + emission), then TAA where it runs", "radiance", {0, 1, 2}},
};

/* --split-lighting: what a per-channel buffer's meaning is prefixed with */
static const char *const channel_meaning[SVGF_MAX_CHANNELS] = {
	"direct channel (NEE at the primary hit + the emission its scattered ray finds): ",
	"indirect channel (everything after one scattering event at the primary hit): ",
};

/* The albedo (emission false) or the front-side emission of the visible
 * surface, as demodulation takes them: the material of the G-buffer id's
 * instance (gb_id_pack, gbuffer_pack.glsl) at the last frame's time; 0 on
 * the sky. */
static int
read_material(struct renderer *r, bool emission, float *img)
{
	const struct scene *sc = r->scene;
	TRY(dump_read_image(r, r->gb.id[GB_KEPT], img));
	for (size_t i = 0, n = (size_t)r->o.width * r->o.height; i < n; i++) {
		uint32_t id = (uint32_t)img[i * 4];
		float v[3] = {0.0f, 0.0f, 0.0f};
		if (id != 0 && (id >> 1) - 1 < sc->instance_count) {
			const struct scene_material *m = &sc->materials[sc->instances[(id >> 1) - 1].material];
			if (!emission)
				memcpy(v, m->albedo, sizeof(v));
			else if ((id & 1u) == 0)
				scene_material_emission(m, r->frame_t, v);
		}
		memcpy(&img[i * 4], v, sizeof(v));
		img[i * 4 + 3] = 1.0f;
	}
	return 0;
}

static uint32_t
source(struct renderer *r, uint32_t b, uint32_t c)
{
	uint32_t s = last_slot(r);
	const struct svgf_channel *ch = &r->sv.ch[c];
	switch (b) {
	case DB_INPUT: return ch->snap_in;
	case DB_HISTORY: return ch->hist[s];
	case DB_FILTERED: return ch->final_ping;
	case DB_TAA_HISTORY: return r->taa.hist;
	default: return r->resolve_in;
	}
}

/* Buffer b of channel c into img (w*h*4 floats): the G-buffer's in the
 * layouts of dump_read_gbuffer (scratch: w*h*4 floats). */
static int
read_buffer(struct renderer *r, uint32_t b, uint32_t c, float *img, float *scratch)
{
	if (b == DB_DEPTH || b == DB_MOTION)
		return dump_read_gbuffer(r, img, scratch);
	if (b == DB_NORMAL || b == DB_ID)
		return dump_read_gbuffer(r, scratch, img);
	if (b == DB_MOMENTS)
		return dump_read_moments(r, c, img);
	if (b == DB_ALBEDO || b == DB_EMISSION)
		return read_material(r, b == DB_EMISSION, img);
	return dump_read_image(r, source(r, b, c), img);
}

int
dump_frame(struct dump *d, struct renderer *r, struct mem *m, uint32_t frame)
{
	if (!d->dir)
		return 0;
	if (!d->index.fp) { /* opened here, not in dump_prepare: nothing to close if setup fails */
		char path[OUTFILE_PATH_MAX];
		snprintf(path, sizeof(path), "%s/index.json", d->dir);
		TRY(outfile_open(&d->index, path));
		json_init(&d->json, d->index.fp);
		json_array(&d->json, JSON_LINES);
	}
	size_t n = (size_t)r->o.width * r->o.height;
	arena_temp t = arena_temp_begin(&m->permanent);
	float *img = arena_push(&m->permanent, float, n * 4);
	float *scratch = arena_push(&m->permanent, float, n * 4);
	float *rgb = arena_push(&m->permanent, float, n * 3);
	int st = 0;
	bool split = r->sv.channels > 1;
	for (uint32_t e = 0; e < DB_N * r->sv.channels && st == 0; e++) {
		uint32_t b = e % DB_N, c = e / DB_N;
		const struct dump_buffer *db = &buffers[b];
		if ((c > 0 && !db->per_channel) || ((b == DB_TAA_HISTORY || b == DB_TAA_CLIP) && !r->taa.enabled))
			continue;
		if (b == DB_OUTPUT) {
			const float *hdr;
			st = renderer_read(r, NULL, &hdr);
			if (st == 0)
				memcpy(img, hdr, n * 4 * sizeof(float));
		} else {
			st = read_buffer(r, b, c, img, scratch);
		}
		if (st != 0)
			break;
		pick(img, rgb, n, db->c[0], db->c[1], db->c[2]);
		char name[48], file[64], path[1024];
		snprintf(name, sizeof(name), "%s%s", db->name, c == SVGF_CHANNEL_INDIRECT ? "_indirect" : "");
		snprintf(file, sizeof(file), "f%04u_%s.pfm", frame, name);
		snprintf(path, sizeof(path), "%s/%s", d->dir, file);
		st = image_write_pfm(path, rgb, r->o.width, r->o.height, 3, r->o.width * 3);
		if (st == 0) {
			char meaning[512];
			snprintf(meaning, sizeof(meaning), "%s%s", split && db->per_channel ? channel_meaning[c] : "",
				 db->meaning);
			json_object(&d->json, 0);
			json_kv_uint(&d->json, "frame", frame);
			json_kv_string(&d->json, "buffer", name);
			json_kv_string(&d->json, "file", file);
			json_kv_string(&d->json, "meaning", meaning);
			json_kv_string(&d->json, "units", db->units);
			json_end(&d->json);
		}
	}
	arena_temp_end(t);
	return st;
}

static uint8_t
u8(float v)
{
	v = v != v ? 0.0f : fminf(fmaxf(v, 0.0f), 1.0f);
	return (uint8_t)lrintf(v * 255.0f);
}

int
dump_write_view(struct dump *d, struct renderer *r, struct mem *m, const char *path)
{
	size_t n = (size_t)r->o.width * r->o.height;
	uint32_t image = UINT32_MAX, gb = DB_N;
	int c[3] = {0, 1, 2};
	switch (d->view) {
	case DUMP_VIEW_MOTION: gb = DB_MOTION; c[0] = 2; c[1] = 3; c[2] = -1; break;
	case DUMP_VIEW_DEPTH: gb = DB_DEPTH; c[1] = c[2] = 0; break;
	case DUMP_VIEW_NORMAL: gb = DB_NORMAL; break;
	case DUMP_VIEW_ID: gb = DB_ID; c[0] = c[1] = c[2] = 3; break;
	case DUMP_VIEW_ALBEDO: gb = DB_ALBEDO; break;
	/* --split-lighting: the direct channel's (dump_view_help) */
	case DUMP_VIEW_VARIANCE: gb = DB_MOMENTS; c[0] = c[1] = c[2] = 1; break;
	case DUMP_VIEW_HISTORY: gb = DB_MOMENTS; c[0] = c[1] = c[2] = 2; break;
	case DUMP_VIEW_TAA: image = r->resolve_in; c[0] = c[1] = c[2] = 3; break;
	default: image = r->sv.snap_iter; break;
	}
	arena_temp t = arena_temp_begin(&m->permanent);
	float *img = arena_push(&m->permanent, float, n * 4);
	float *rgb = arena_push(&m->permanent, float, n * 3);
	int st;
	if (gb != DB_N) {
		float *scratch = arena_push(&m->permanent, float, n * 4);
		st = read_buffer(r, gb, 0, img, scratch);
	} else {
		st = dump_read_image(r, image, img);
	}
	if (st == 0)
		pick(img, rgb, n, c[0], c[1], c[2]);
	size_t len = strlen(path);
	if (st == 0 && len >= 4 && strcmp(path + len - 4, ".pfm") == 0) {
		st = image_write_pfm(path, rgb, r->o.width, r->o.height, 3, r->o.width * 3);
	} else if (st == 0) {
		float hi = 0.0f;
		for (size_t i = 0; i < n * 3; i++)
			hi = fmaxf(hi, rgb[i]);
		uint8_t *px = arena_push(&m->permanent, uint8_t, n * 4);
		for (size_t i = 0; i < n; i++) {
			const float *v = &rgb[i * 3];
			float o[3];
			for (int k = 0; k < 3; k++) {
				switch (d->view) {
				case DUMP_VIEW_MOTION: o[k] = k < 2 ? 0.5f + v[k] / 16.0f : 0.5f; break;
				case DUMP_VIEW_DEPTH: o[k] = v[k] > 0.0f && hi > 0.0f ? 1.0f - v[k] / hi : 0.0f; break;
				case DUMP_VIEW_NORMAL: o[k] = 0.5f + 0.5f * v[k]; break;
				case DUMP_VIEW_ID: {
					uint32_t id = (uint32_t)v[0] * 2654435761u; /* Knuth's multiplicative hash */
					o[k] = v[0] == 0.0f ? 0.0f : 0.25f + 0.75f * (float)((id >> (8 * k + 8)) & 255u) / 255.0f;
					break;
				}
				case DUMP_VIEW_VARIANCE: o[k] = hi > 0.0f ? sqrtf(fmaxf(v[k], 0.0f) / hi) : 0.0f; break;
				case DUMP_VIEW_HISTORY: o[k] = v[k] / (float)SV_MAX_HISTORY; break;
				case DUMP_VIEW_ITERATION: o[k] = v[k] / (1.0f + v[k]); break;
				default: o[k] = v[k]; break;
				}
				px[i * 4 + (size_t)k] = u8(o[k]);
			}
			px[i * 4 + 3] = 255;
		}
		st = image_write_png(&m->driver, path, px, r->o.width, r->o.height, r->o.width * 4);
	}
	arena_temp_end(t);
	return st;
}

int
dump_finish(struct dump *d)
{
	if (!d->index.fp)
		return 0;
	json_finish(&d->json);
	return outfile_commit(&d->index);
}
