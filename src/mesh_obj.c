/* mesh_obj.c: Wavefront OBJ as common tools write it (see mesh_load.h).
 *
 * v, vn and f (v, v/vt, v//vn, v/vt/vn, negative = relative), polygons
 * fanned; vt, o, g, s, usemtl, mtllib, l, p ignored. Two passes: the first
 * counts, so every array is pushed once at its final size. A vertex is a
 * distinct (v, vn) pair, since OBJ normals belong to face corners.
 */
#include "mesh_load.h"

#include "err.h"
#include "text.h"

#include <string.h>

struct obj_counts {
	uint64_t v, vn, corners, tris;
};

static bool
ignored(const char *tok, size_t len)
{
	static const char *const words[] = {"vt", "o", "g", "s", "usemtl", "mtllib", "l", "p", "vp"};
	for (size_t i = 0; i < ARRAY_SIZE(words); i++)
		if (text_tok_is(tok, len, words[i]))
			return true;
	return false;
}

static int
count_pass(const char *name, const uint8_t *data, size_t size, struct obj_counts *c)
{
	struct text_reader t;
	text_init(&t, name, data, size, '#');
	memset(c, 0, sizeof(*c));
	do {
		const char *tok;
		size_t len;
		if (!text_token(&t, &tok, &len))
			continue;
		if (text_tok_is(tok, len, "v")) {
			c->v++;
		} else if (text_tok_is(tok, len, "vn")) {
			c->vn++;
		} else if (text_tok_is(tok, len, "f")) {
			uint64_t n = 0;
			while (text_token(&t, &tok, &len))
				n++;
			if (n < 3)
				return err_input(name, t.line, "face with %llu vertices (at least 3)",
						 (unsigned long long)n);
			c->corners += n;
			c->tris += n - 2;
		} else if (!ignored(tok, len)) {
			return err_input(name, t.line, "unknown OBJ keyword '%.*s'",
					 (int)(len < 40 ? len : 40), tok);
		}
		if (c->v > MESH_MAX_COUNT || c->vn > MESH_MAX_COUNT || c->corners > MESH_MAX_COUNT ||
		    c->tris > MESH_MAX_COUNT)
			return err_input(name, t.line, "more than %u vertices or triangles", MESH_MAX_COUNT);
	} while (text_next_line(&t));
	if (c->tris == 0)
		return err_input(name, 0, "mesh has no triangles");
	return 0;
}

/* (v, vn) -> output vertex, open addressing */
struct pair_table {
	uint64_t *keys;
	uint32_t *vals;
	uint32_t mask;
};

/* One "v", "v/vt", "v//vn" or "v/vt/vn" corner. */
static int
parse_corner(struct text_reader *t, const char *tok, size_t len, uint64_t nv, uint64_t nn,
	     uint32_t *vi, uint32_t *ni)
{
	const char *parts[3] = {tok, NULL, NULL};
	size_t plen[3] = {len, 0, 0};
	int np = 1;
	for (size_t i = 0; i < len; i++)
		if (tok[i] == '/') {
			if (np == 3)
				return err_input(t->name, t->line, "bad face corner '%.*s'",
						 (int)(len < 40 ? len : 40), tok);
			plen[np - 1] = (size_t)(&tok[i] - parts[np - 1]);
			parts[np] = &tok[i + 1];
			plen[np] = len - i - 1;
			np++;
		}
	const uint64_t counts[3] = {nv, 0, nn};
	uint32_t res[3] = {UINT32_MAX, UINT32_MAX, UINT32_MAX};
	for (int k = 0; k < np; k++) {
		if (k == 1 || (k == 2 && plen[k] == 0))
			continue; /* texture coordinates are not used */
		int64_t x;
		if (text_tok_int(parts[k], plen[k], &x) != 0)
			return err_input(t->name, t->line, "bad index in face corner '%.*s'",
					 (int)(len < 40 ? len : 40), tok);
		int64_t n = (int64_t)counts[k];
		/* 1-based; negative counts back from the last one defined so far */
		int64_t i = x > 0 ? x - 1 : n + x;
		if (x == 0 || i < 0 || i >= n)
			return err_input(t->name, t->line, "%s index %lld out of range (%lld defined)",
					 k == 0 ? "vertex" : "normal", (long long)x, (long long)n);
		res[k] = (uint32_t)i;
	}
	*vi = res[0];
	*ni = res[2];
	return 0;
}

int
mesh_parse_obj(arena *a, const char *name, const uint8_t *data, size_t size, struct scene_mesh *out)
{
	memset(out, 0, sizeof(*out));
	TRY(err_text_nul(name, data, size));
	struct obj_counts c;
	TRY(count_pass(name, data, size, &c));

	arena_temp tmp = arena_temp_begin(a);
	int r = 0;
	uint32_t cap = 16;
	while (cap < c.corners * 2)
		cap *= 2;
	float *vp = arena_try_push(a, sizeof(float), 3u * (size_t)c.v, 16);
	float *vn = arena_try_push(a, sizeof(float), 3u * (size_t)c.vn + 3u, 16);
	struct pair_table pt = {arena_try_push(a, sizeof(uint64_t), cap, 16),
				arena_try_push(a, sizeof(uint32_t), cap, 16), cap - 1};
	out->positions = arena_try_push(a, sizeof(float), 3u * (size_t)c.corners, 16);
	out->normals = c.vn ? arena_try_push(a, sizeof(float), 3u * (size_t)c.corners, 16) : NULL;
	out->indices = arena_try_push(a, sizeof(uint32_t), 3u * (size_t)c.tris, 16);
	if (!vp || !vn || !pt.keys || !pt.vals || !out->positions || (c.vn && !out->normals) ||
	    !out->indices) {
		err_input(name, 0, "mesh does not fit: arena '%s' has %zu bytes left", a->name,
			  arena_left(a));
		r = FAUST_EXIT_MEMORY;
		goto fail;
	}
	memset(pt.keys, 0xFF, sizeof(uint64_t) * cap);

	struct text_reader t;
	text_init(&t, name, data, size, '#');
	uint64_t nv = 0, nn = 0;
	uint32_t nout = 0, ntri = 0;
	do {
		const char *tok;
		size_t len;
		if (!text_token(&t, &tok, &len))
			continue;
		if (text_tok_is(tok, len, "v") || text_tok_is(tok, len, "vn")) {
			bool isv = len == 1;
			float *dst = isv ? &vp[nv * 3] : &vn[nn * 3];
			for (int k = 0; k < 3 && r == 0; k++)
				r = text_float(&t, isv ? "vertex coordinate" : "normal coordinate", &dst[k]);
			if (r)
				goto fail;
			if (isv)
				nv++;
			else
				nn++;
		} else if (text_tok_is(tok, len, "f")) {
			uint32_t first = 0, prev = 0, k = 0;
			while (text_token(&t, &tok, &len)) {
				uint32_t vi = 0, ni = UINT32_MAX;
				if ((r = parse_corner(&t, tok, len, nv, nn, &vi, &ni)) != 0)
					goto fail;
				uint64_t key = ((uint64_t)vi << 32) | ni;
				uint32_t h = (uint32_t)((key * 0x9E3779B97F4A7C15ull) >> 32) & pt.mask;
				while (pt.keys[h] != UINT64_MAX && pt.keys[h] != key)
					h = (h + 1) & pt.mask;
				if (pt.keys[h] == UINT64_MAX) {
					pt.keys[h] = key;
					pt.vals[h] = nout;
					memcpy(&out->positions[nout * 3u], &vp[(size_t)vi * 3], sizeof(float) * 3);
					if (out->normals && ni != UINT32_MAX)
						memcpy(&out->normals[nout * 3u], &vn[(size_t)ni * 3],
						       sizeof(float) * 3);
					/* no vn here: left zero, mesh_finish computes one */
					nout++;
				}
				uint32_t o = pt.vals[h];
				if (k == 0)
					first = o;
				else if (k >= 2) {
					uint32_t *tri = &out->indices[ntri * 3u];
					tri[0] = first;
					tri[1] = prev;
					tri[2] = o;
					ntri++;
				}
				prev = o;
				k++;
			}
		}
	} while (text_next_line(&t));
	out->vertex_count = nout;
	out->triangle_count = ntri;
fail:
	return mesh_parsed(a, tmp, name, out, r);
}
