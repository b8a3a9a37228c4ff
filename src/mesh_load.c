/* mesh_load.c: what every mesh loader shares (see mesh_load.h): file
 * reading, the loader picked by extension, the growing triangle list,
 * mesh_finish and mesh_keep. The parsers are mesh_off.c, mesh_obj.c and
 * mesh_ply.c. */
#include "mesh_load.h"

#include "err.h"
#include "meshgen.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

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
	uint8_t *buf = n < arena_left(a) ? arena_try_push(a, 1, n + 1, 16) : NULL;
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

/* Orders x and y by address. */
static void
span_order(struct span *x, struct span *y)
{
	if (*y->ptr < *x->ptr) {
		struct span t = *x;
		*x = *y;
		*y = t;
	}
}

/* Moves sp's array to at (rounded up to 16) and returns the end of it. */
static uintptr_t
span_move(const struct span *sp, uintptr_t at)
{
	at = (at + 15u) & ~(uintptr_t)15u;
	uint8_t *dst = (uint8_t *)at;
	if (*sp->ptr != dst)
		memmove(dst, *sp->ptr, sp->bytes);
	*sp->ptr = dst;
	return at + sp->bytes;
}

void
mesh_keep(arena_temp t, struct scene_mesh *m)
{
	arena *a = t.a;
	struct span p = {(uint8_t **)&m->positions, sizeof(float) * 3u * m->vertex_count};
	struct span n = {(uint8_t **)&m->normals, sizeof(float) * 3u * m->vertex_count};
	struct span i = {(uint8_t **)&m->indices, sizeof(uint32_t) * 3u * m->triangle_count};
	/* move the lowest first: each lands at or below where it was */
	span_order(&p, &n);
	span_order(&n, &i);
	span_order(&p, &n);
	uintptr_t at = span_move(&i, span_move(&n, span_move(&p, (uintptr_t)a->base + t.pos)));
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

int
mesh_parsed(arena *a, arena_temp tmp, const char *name, struct scene_mesh *m, int r)
{
	if (r == 0)
		r = mesh_finish(a, name, m, false);
	if (r == 0) {
		mesh_keep(tmp, m);
		return 0;
	}
	arena_temp_end(tmp);
	memset(m, 0, sizeof(*m));
	return r;
}
