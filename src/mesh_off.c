/* mesh_off.c: the OFF parser, and what all mesh loaders share (see
 * mesh_load.h): the text reader, file reading, mesh_finish, mesh_keep. */
#include "mesh_load.h"

#include "err.h"
#include "meshgen.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- text reader ---- */

void
mesh_text_init(struct mesh_text *t, const char *name, const uint8_t *data, size_t size, char comment)
{
	t->p = data;
	t->end = data + size;
	t->name = name;
	t->line = 1;
	t->comment = comment;
}

static bool
is_blank(uint8_t c)
{
	return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

static void
skip_blanks(struct mesh_text *t)
{
	while (t->p < t->end && is_blank(*t->p))
		t->p++;
}

bool
mesh_text_more(struct mesh_text *t)
{
	skip_blanks(t);
	return t->p < t->end && *t->p != '\n' && !(t->comment && *t->p == (uint8_t)t->comment);
}

bool
mesh_text_token(struct mesh_text *t, const char **tok, size_t *len)
{
	if (!mesh_text_more(t)) {
		*tok = "";
		*len = 0;
		return false;
	}
	if (*t->p == '"') {
		const uint8_t *s = ++t->p;
		while (t->p < t->end && *t->p != '"' && *t->p != '\n')
			t->p++;
		*tok = (const char *)s;
		*len = (size_t)(t->p - s);
		if (t->p < t->end && *t->p == '"')
			t->p++;
		return true;
	}
	const uint8_t *s = t->p;
	while (t->p < t->end && !is_blank(*t->p) && *t->p != '\n')
		t->p++;
	*tok = (const char *)s;
	*len = (size_t)(t->p - s);
	return true;
}

bool
mesh_text_next_line(struct mesh_text *t)
{
	while (t->p < t->end && *t->p != '\n')
		t->p++;
	if (t->p >= t->end)
		return false;
	t->p++;
	if (t->p >= t->end)
		return false; /* no line after the last newline: messages name the last one */
	t->line++;
	return true;
}

bool
mesh_tok_is(const char *tok, size_t len, const char *s)
{
	return strlen(s) == len && memcmp(tok, s, len) == 0;
}

/* strtod needs NUL: numbers longer than this are not numbers we accept */
#define NUM_MAX 64

int
mesh_tok_float(const char *tok, size_t len, double *out)
{
	char buf[NUM_MAX];
	if (len == 0 || len >= sizeof(buf))
		return -1;
	memcpy(buf, tok, len);
	buf[len] = '\0';
	/* decimal only: strtod would also take hex floats, "nan(...)", "infinity" */
	for (size_t i = 0; i < len; i++)
		if (!strchr("0123456789+-.eE", buf[i]))
			return buf[i] == 'n' || buf[i] == 'N' || buf[i] == 'i' || buf[i] == 'I' ? 1 : -1;
	char *e;
	errno = 0;
	double v = strtod(buf, &e);
	if (e != buf + len)
		return -1;
	if (!isfinite(v) || fabs(v) > 3.4028234663852886e38)
		return 1;
	*out = v;
	return 0;
}

int
mesh_tok_int(const char *tok, size_t len, int64_t *out)
{
	char buf[NUM_MAX];
	if (len == 0 || len >= sizeof(buf))
		return -1;
	memcpy(buf, tok, len);
	buf[len] = '\0';
	for (size_t i = 0; i < len; i++)
		if (!strchr("0123456789+-", buf[i]))
			return -1;
	char *e;
	errno = 0;
	long long v = strtoll(buf, &e, 10);
	if (e != buf + len || errno != 0)
		return -1;
	*out = v;
	return 0;
}

/* tokens in messages: bounded, so a megabyte of garbage stays one line */
#define TOK_SHOW 40

int
mesh_text_float(struct mesh_text *t, const char *what, float *out)
{
	const char *tok;
	size_t len;
	if (!mesh_text_token(t, &tok, &len))
		return err_input(t->name, t->line, "missing %s", what);
	double v;
	int r = mesh_tok_float(tok, len, &v);
	int show = (int)(len < TOK_SHOW ? len : TOK_SHOW);
	if (r > 0)
		return err_input(t->name, t->line, "%s is not a finite number: '%.*s'", what, show, tok);
	if (r < 0)
		return err_input(t->name, t->line, "bad number for %s: '%.*s'", what, show, tok);
	*out = (float)v;
	return 0;
}

int
mesh_text_uint(struct mesh_text *t, const char *what, uint64_t max, uint64_t *out)
{
	const char *tok;
	size_t len;
	if (!mesh_text_token(t, &tok, &len))
		return err_input(t->name, t->line, "missing %s", what);
	int64_t v;
	int show = (int)(len < TOK_SHOW ? len : TOK_SHOW);
	if (mesh_tok_int(tok, len, &v) != 0)
		return err_input(t->name, t->line, "bad integer for %s: '%.*s'", what, show, tok);
	if (v < 0 || (uint64_t)v > max)
		return err_input(t->name, t->line, "%s out of range: %lld (0..%llu)", what, (long long)v,
				 (unsigned long long)max);
	*out = (uint64_t)v;
	return 0;
}

/* ---- files and memory ---- */

int
mesh_read_file(arena *a, const char *path, uint8_t **data, size_t *size)
{
	/* O_NONBLOCK: a FIFO or device named as a mesh must not hang the open */
	int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
	if (fd < 0)
		return err_input(path, 0, "cannot open: %s", strerror(errno));
	struct stat st;
	if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
		close(fd);
		return err_input(path, 0, "not a regular file");
	}
	FILE *f = fdopen(fd, "rb");
	if (!f) {
		close(fd);
		return err_input(path, 0, "cannot open: %s", strerror(errno));
	}
	size_t n = (size_t)st.st_size;
	/* the file must leave room for what is parsed out of it */
	if (n >= arena_left(a)) {
		fclose(f);
		err_input(path, 0, "file is %zu bytes, arena '%s' has %zu left; raise it with --arena-mib",
			  n, a->name, arena_left(a));
		return FAUST_EXIT_MEMORY;
	}
	uint8_t *buf = arena_try_push(a, 1, n + 1, 16);
	if (!buf) {
		fclose(f);
		err_input(path, 0, "file is %zu bytes, arena '%s' has %zu left; raise it with --arena-mib",
			  n, a->name, arena_left(a));
		return FAUST_EXIT_MEMORY;
	}
	size_t got = fread(buf, 1, n, f);
	int bad = ferror(f);
	fclose(f);
	if (got != n || bad)
		return err_input(path, 0, "read error (%zu of %zu bytes)", got, n);
	buf[n] = '\0';
	*data = buf;
	*size = n;
	return 0;
}

void
mesh_set_name(struct scene_mesh *m, const char *path)
{
	const char *b = strrchr(path, '/');
	b = b ? b + 1 : path;
	memset(m->name, 0, sizeof(m->name));
	strncpy(m->name, b, sizeof(m->name) - 1);
}

static bool
ends_with(const char *s, const char *suffix)
{
	size_t n = strlen(s), k = strlen(suffix);
	return n >= k && strcasecmp(s + n - k, suffix) == 0;
}

int
mesh_load_file(arena *a, const char *path, struct scene_mesh *out)
{
	int (*parse)(arena *, const char *, const uint8_t *, size_t, struct scene_mesh *);
	if (ends_with(path, ".off"))
		parse = mesh_parse_off;
	else if (ends_with(path, ".obj"))
		parse = mesh_parse_obj;
	else if (ends_with(path, ".ply"))
		parse = mesh_parse_ply;
	else
		return err_input(path, 0, "unknown mesh format (want .off, .obj or .ply)");
	arena_temp t = arena_temp_begin(a);
	uint8_t *data = NULL;
	size_t size = 0;
	int r = mesh_read_file(a, path, &data, &size);
	if (r == 0)
		r = parse(a, path, data, size, out);
	if (r != 0) {
		arena_temp_end(t);
		return r;
	}
	mesh_keep(t, out);
	mesh_set_name(out, path);
	return 0;
}

int
mesh_tris_add(struct mesh_tris *tl, const char *name, uint32_t i0, uint32_t i1, uint32_t i2)
{
	if (tl->count >= MESH_MAX_COUNT) {
		err_input(name, 0, "more than %u triangles", MESH_MAX_COUNT);
		return FAUST_EXIT_INPUT;
	}
	uint32_t *p = arena_try_push(tl->a, sizeof(uint32_t), 3, _Alignof(uint32_t));
	if (!p) {
		err_input(name, 0, "mesh does not fit: arena '%s' full after %u triangles; raise it with --arena-mib",
			  tl->a->name, tl->count);
		return FAUST_EXIT_MEMORY;
	}
	if (tl->count == 0)
		tl->base = p;
	else if (p != tl->base + 3u * tl->count) {
		/* a push in between would break the array: a bug, not bad input */
		return err_fail(FAUST_EXIT_FAIL, "mesh_tris_add: interleaved arena pushes");
	}
	p[0] = i0;
	p[1] = i1;
	p[2] = i2;
	tl->count++;
	return 0;
}

struct span {
	uint8_t **ptr;
	size_t bytes;
};

void
mesh_keep(arena_temp t, struct scene_mesh *m)
{
	arena *a = t.a;
	struct span s[3] = {
		{(uint8_t **)&m->positions, sizeof(float) * 3u * m->vertex_count},
		{(uint8_t **)&m->normals, sizeof(float) * 3u * m->vertex_count},
		{(uint8_t **)&m->indices, sizeof(uint32_t) * 3u * m->triangle_count},
	};
	/* move the lowest first: each lands at or below where it was */
	for (int i = 0; i < 3; i++)
		for (int j = i + 1; j < 3; j++)
			if (*s[j].ptr < *s[i].ptr) {
				struct span x = s[i];
				s[i] = s[j];
				s[j] = x;
			}
	uintptr_t at = (uintptr_t)a->base + t.pos;
	for (int i = 0; i < 3; i++) {
		at = (at + 15u) & ~(uintptr_t)15u;
		uint8_t *dst = (uint8_t *)at;
		if (*s[i].ptr != dst)
			memmove(dst, *s[i].ptr, s[i].bytes);
		*s[i].ptr = dst;
		at += s[i].bytes;
	}
	size_t end = (size_t)(at - (uintptr_t)a->base);
#ifdef FAUST_POISON
	if (a->pos > end)
		memset(a->base + end, 0xA5, a->pos - end);
#endif
	a->pos = end;
}

/* ---- finishing ---- */

static void
face_cross(const float *pos, const uint32_t *tri, double c[3])
{
	const float *p0 = &pos[tri[0] * 3u], *p1 = &pos[tri[1] * 3u], *p2 = &pos[tri[2] * 3u];
	/* double: float coordinates near FLT_MAX would overflow a float cross product */
	double e1[3], e2[3];
	for (int k = 0; k < 3; k++) {
		e1[k] = (double)p1[k] - (double)p0[k];
		e2[k] = (double)p2[k] - (double)p0[k];
	}
	c[0] = e1[1] * e2[2] - e1[2] * e2[1];
	c[1] = e1[2] * e2[0] - e1[0] * e2[2];
	c[2] = e1[0] * e2[1] - e1[1] * e2[0];
}

static bool
unit_from(const double v[3], float out[3])
{
	double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
	if (!(l > 0) || !isfinite(l))
		return false;
	for (int k = 0; k < 3; k++)
		out[k] = (float)(v[k] / l);
	return true;
}

int
mesh_finish(arena *a, const char *name, struct scene_mesh *m, bool quiet)
{
	if (m->vertex_count == 0 || m->triangle_count == 0)
		return err_input(name, 0, "mesh has no triangles");
	for (uint32_t i = 0; i < m->vertex_count * 3u; i++)
		if (!isfinite(m->positions[i]))
			return err_input(name, 0, "vertex %u: coordinate is not finite", i / 3u);
	uint32_t kept = 0, dropped = 0;
	for (uint32_t f = 0; f < m->triangle_count; f++) {
		const uint32_t *tri = &m->indices[f * 3u];
		if (tri[0] >= m->vertex_count || tri[1] >= m->vertex_count || tri[2] >= m->vertex_count)
			return err_input(name, 0, "triangle %u: vertex index out of range", f);
		double c[3];
		face_cross(m->positions, tri, c);
		if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] ||
		    c[0] * c[0] + c[1] * c[1] + c[2] * c[2] == 0) {
			dropped++;
			continue;
		}
		memmove(&m->indices[kept * 3u], tri, sizeof(uint32_t) * 3);
		kept++;
	}
	m->triangle_count = kept;
	if (kept == 0)
		return err_input(name, 0, "mesh has no triangles (%u degenerate dropped)", dropped);
	if (dropped && !quiet)
		fprintf(stderr, "%s: warning: dropped %u degenerate triangle%s\n", name, dropped,
			dropped == 1 ? "" : "s");

	bool given = m->normals != NULL;
	if (!given) {
		m->normals = arena_try_push(a, sizeof(float), 3u * (size_t)m->vertex_count, 16);
		if (!m->normals) {
			err_input(name, 0, "mesh does not fit: arena '%s' full", a->name);
			return FAUST_EXIT_MEMORY;
		}
	}
	arena_temp tmp = arena_temp_begin(a);
	double *acc = arena_try_push(a, sizeof(double), 3u * (size_t)m->vertex_count, 16);
	if (!acc) {
		arena_temp_end(tmp);
		err_input(name, 0, "mesh does not fit: arena '%s' full", a->name);
		return FAUST_EXIT_MEMORY;
	}
	/* area weighting: the cross product's length is twice the area */
	for (uint32_t f = 0; f < kept; f++) {
		const uint32_t *tri = &m->indices[f * 3u];
		double c[3];
		face_cross(m->positions, tri, c);
		for (int j = 0; j < 3; j++)
			for (int k = 0; k < 3; k++)
				acc[tri[j] * 3u + (uint32_t)k] += c[k];
	}
	for (uint32_t v = 0; v < m->vertex_count; v++) {
		float *n = &m->normals[v * 3u];
		if (given) {
			double g[3] = {n[0], n[1], n[2]};
			if (unit_from(g, n))
				continue;
		}
		if (!unit_from(&acc[v * 3u], n))
			n[0] = n[1] = n[2] = 0;
	}
	/* sums that cancelled (a vertex between opposite faces): a face's normal */
	for (uint32_t f = 0; f < kept; f++) {
		const uint32_t *tri = &m->indices[f * 3u];
		for (int j = 0; j < 3; j++) {
			float *n = &m->normals[tri[j] * 3u];
			if (n[0] == 0 && n[1] == 0 && n[2] == 0) {
				double c[3];
				face_cross(m->positions, tri, c);
				unit_from(c, n);
			}
		}
	}
	for (uint32_t v = 0; v < m->vertex_count; v++) {
		float *n = &m->normals[v * 3u];
		if (n[0] == 0 && n[1] == 0 && n[2] == 0)
			n[1] = 1; /* unused vertex: any unit vector */
	}
	arena_temp_end(tmp);
	mesh_compute_bounds(m);
	return 0;
}

/* ---- OFF ---- */

/* Next line with a token on it; false at the end of the file. */
static bool
next_content_line(struct mesh_text *t)
{
	while (!mesh_text_more(t))
		if (!mesh_text_next_line(t))
			return false;
	return true;
}

int
mesh_parse_off(arena *a, const char *name, const uint8_t *data, size_t size, struct scene_mesh *out)
{
	memset(out, 0, sizeof(*out));
	TRY(err_text_nul(name, data, size));
	struct mesh_text t;
	mesh_text_init(&t, name, data, size, '#');
	const char *tok;
	size_t len;
	if (!next_content_line(&t) || !mesh_text_token(&t, &tok, &len) || !mesh_tok_is(tok, len, "OFF"))
		return err_input(name, t.line, "not an OFF file (first word must be OFF)");
	if (!mesh_text_more(&t) && (!mesh_text_next_line(&t) || !next_content_line(&t)))
		return err_input(name, t.line, "missing vertex and face counts");
	uint64_t nv = 0, nf = 0, ne = 0;
	TRY(mesh_text_uint(&t, "vertex count", MESH_MAX_COUNT, &nv));
	TRY(mesh_text_uint(&t, "face count", MESH_MAX_COUNT, &nf));
	if (mesh_text_more(&t))
		TRY(mesh_text_uint(&t, "edge count", UINT64_MAX >> 1, &ne));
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
		if (!mesh_text_next_line(&t) || !next_content_line(&t)) {
			r = err_input(name, t.line, "file ends after %u of %llu vertices", v,
				      (unsigned long long)nv);
			goto fail;
		}
		for (int k = 0; k < 3 && r == 0; k++)
			r = mesh_text_float(&t, "coordinate", &out->positions[v * 3u + (uint32_t)k]);
		if (r)
			goto fail;
	}
	struct mesh_tris tl = {a, NULL, 0};
	for (uint32_t f = 0; f < nf; f++) {
		if (!mesh_text_next_line(&t) || !next_content_line(&t)) {
			r = err_input(name, t.line, "file ends after %u of %llu faces", f,
				      (unsigned long long)nf);
			goto fail;
		}
		uint64_t n = 0, i0 = 0, prev = 0;
		if ((r = mesh_text_uint(&t, "face size", MESH_MAX_COUNT, &n)) != 0)
			goto fail;
		if (n < 3) {
			r = err_input(name, t.line, "face with %llu vertices (at least 3)", (unsigned long long)n);
			goto fail;
		}
		for (uint64_t k = 0; k < n; k++) {
			uint64_t idx = 0;
			if (!mesh_text_more(&t)) {
				r = err_input(name, t.line, "face has %llu of its %llu indices",
					      (unsigned long long)k, (unsigned long long)n);
				goto fail;
			}
			if ((r = mesh_text_uint(&t, "vertex index", nv - 1, &idx)) != 0)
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
	if ((r = mesh_finish(a, name, out, false)) != 0)
		goto fail;
	mesh_keep(tmp, out);
	return 0;
fail:
	arena_temp_end(tmp);
	memset(out, 0, sizeof(*out));
	return r;
}
