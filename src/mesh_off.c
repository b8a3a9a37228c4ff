/* mesh_off.c: the OFF parser (see mesh_load.h). */
#include "mesh_load.h"

#include "err.h"
#include "text.h"

#include <string.h>

/* Next line with a token on it; false at the end of the file. */
static bool
next_content_line(struct text_reader *t)
{
	while (!text_more(t))
		if (!text_next_line(t))
			return false;
	return true;
}

int
mesh_parse_off(arena *a, const char *name, const uint8_t *data, size_t size, struct scene_mesh *out)
{
	memset(out, 0, sizeof(*out));
	TRY(err_text_nul(name, data, size));
	struct text_reader t;
	text_init(&t, name, data, size, '#');
	const char *tok;
	size_t len;
	if (!next_content_line(&t) || !text_token(&t, &tok, &len) || !text_tok_is(tok, len, "OFF"))
		return err_input(name, t.line, "not an OFF file (first word must be OFF)");
	if (!text_more(&t) && (!text_next_line(&t) || !next_content_line(&t)))
		return err_input(name, t.line, "missing vertex and face counts");
	uint64_t nv = 0, nf = 0, ne = 0;
	TRY(text_uint(&t, "vertex count", MESH_MAX_COUNT, &nv));
	TRY(text_uint(&t, "face count", MESH_MAX_COUNT, &nf));
	if (text_more(&t))
		TRY(text_uint(&t, "edge count", UINT64_MAX >> 1, &ne));
	/* a vertex line takes at least "0 0 0\n", a face "3 0 1 2\n" */
	size_t left = (size_t)(t.end - t.p);
	if (nv * 6 + nf * 8 > (uint64_t)left + 2)
		return err_input(name, t.line,
				 "header claims %llu vertices and %llu faces but only %zu bytes follow",
				 (unsigned long long)nv, (unsigned long long)nf, left);
	if (nv == 0 || nf == 0)
		return err_input(name, t.line, "mesh has no triangles");

	arena_temp tmp = arena_temp_begin(a);
	int r = 0;
	out->vertex_count = (uint32_t)nv;
	out->positions = arena_try_push(a, sizeof(float), 3u * (size_t)nv, 16);
	if (!out->positions) {
		err_input(name, t.line, "%llu vertices do not fit: arena '%s' has %zu bytes left",
			  (unsigned long long)nv, a->name, arena_left(a));
		r = FAUST_EXIT_MEMORY;
		goto fail;
	}
	for (uint32_t v = 0; v < nv; v++) {
		if (!text_next_line(&t) || !next_content_line(&t)) {
			r = err_input(name, t.line, "file ends after %u of %llu vertices", v,
				      (unsigned long long)nv);
			goto fail;
		}
		for (int k = 0; k < 3 && r == 0; k++)
			r = text_float(&t, "coordinate", &out->positions[v * 3u + (uint32_t)k]);
		if (r)
			goto fail;
	}
	struct mesh_tris tl = {a, NULL, 0};
	for (uint32_t f = 0; f < nf; f++) {
		if (!text_next_line(&t) || !next_content_line(&t)) {
			r = err_input(name, t.line, "file ends after %u of %llu faces", f,
				      (unsigned long long)nf);
			goto fail;
		}
		uint64_t n = 0, i0 = 0, prev = 0;
		if ((r = text_uint(&t, "face size", MESH_MAX_COUNT, &n)) != 0)
			goto fail;
		if (n < 3) {
			r = err_input(name, t.line, "face with %llu vertices (at least 3)", (unsigned long long)n);
			goto fail;
		}
		for (uint64_t k = 0; k < n; k++) {
			uint64_t idx = 0;
			if (!text_more(&t)) {
				r = err_input(name, t.line, "face has %llu of its %llu indices",
					      (unsigned long long)k, (unsigned long long)n);
				goto fail;
			}
			if ((r = text_uint(&t, "vertex index", nv - 1, &idx)) != 0)
				goto fail;
			if (k == 0)
				i0 = idx;
			else if (k >= 2 && (r = mesh_tris_add(&tl, name, (uint32_t)i0, (uint32_t)prev,
							     (uint32_t)idx)) != 0)
				goto fail;
			prev = idx;
		}
	}
	out->indices = tl.base;
	out->triangle_count = tl.count;
fail:
	return mesh_parsed(a, tmp, name, out, r);
}
