/* meshgen.c: quad, box and icosphere (see meshgen.h). */
#include "meshgen.h"

#include <math.h>
#include <string.h>

void
mesh_compute_bounds(struct scene_mesh *m)
{
	for (int k = 0; k < 3; k++) {
		m->bounds_min[k] = INFINITY;
		m->bounds_max[k] = -INFINITY;
	}
	for (uint32_t v = 0; v < m->vertex_count; v++)
		for (int k = 0; k < 3; k++) {
			float x = m->positions[v * 3 + (uint32_t)k];
			m->bounds_min[k] = fminf(m->bounds_min[k], x);
			m->bounds_max[k] = fmaxf(m->bounds_max[k], x);
		}
}

static void
mesh_alloc(arena *a, struct scene_mesh *m, const char *name, uint32_t verts, uint32_t tris)
{
	memset(m, 0, sizeof(*m));
	strncpy(m->name, name, sizeof(m->name) - 1);
	m->vertex_count = verts;
	m->triangle_count = tris;
	m->positions = arena_push(a, float, verts * 3u);
	m->normals = arena_push(a, float, verts * 3u);
	m->indices = arena_push(a, uint32_t, tris * 3u);
}

void
meshgen_quad(arena *a, struct scene_mesh *m)
{
	static const float p[4][3] = {{-0.5f, 0, -0.5f}, {0.5f, 0, -0.5f}, {0.5f, 0, 0.5f}, {-0.5f, 0, 0.5f}};
	/* counter-clockwise seen from +Y */
	static const uint32_t idx[6] = {0, 2, 1, 0, 3, 2};
	mesh_alloc(a, m, "quad", 4, 2);
	for (uint32_t v = 0; v < 4; v++) {
		memcpy(&m->positions[v * 3], p[v], sizeof(p[v]));
		m->normals[v * 3 + 1] = 1.0f;
	}
	memcpy(m->indices, idx, sizeof(idx));
	mesh_compute_bounds(m);
}

void
meshgen_box(arena *a, struct scene_mesh *m)
{
	mesh_alloc(a, m, "box", 24, 12);
	uint32_t v = 0, t = 0;
	for (int axis = 0; axis < 3; axis++)
		for (int sign = -1; sign <= 1; sign += 2) {
			int u = (axis + 1) % 3, w = (axis + 2) % 3;
			static const float cu[4] = {-0.5f, 0.5f, 0.5f, -0.5f};
			static const float cw[4] = {-0.5f, -0.5f, 0.5f, 0.5f};
			for (int c = 0; c < 4; c++) {
				float *pp = &m->positions[(v + (uint32_t)c) * 3];
				float *nn = &m->normals[(v + (uint32_t)c) * 3];
				pp[axis] = 0.5f * (float)sign;
				pp[u] = cu[c];
				pp[w] = cw[c];
				nn[axis] = (float)sign;
			}
			/* (u, w, axis) is right-handed: ccw seen from +axis for 0,1,2 */
			uint32_t *ti = &m->indices[t * 3];
			if (sign > 0) {
				ti[0] = v; ti[1] = v + 1; ti[2] = v + 2;
				ti[3] = v; ti[4] = v + 2; ti[5] = v + 3;
			} else {
				ti[0] = v; ti[1] = v + 2; ti[2] = v + 1;
				ti[3] = v; ti[4] = v + 3; ti[5] = v + 2;
			}
			v += 4;
			t += 2;
		}
	mesh_compute_bounds(m);
}

/* Midpoint of edge (i, j), created once: a small open-addressing table keyed
 * on the ordered pair, in scratch memory sized for the final edge count. */
struct edge_table {
	uint64_t *keys;
	uint32_t *vals;
	uint32_t cap;
};

static uint32_t
edge_mid(struct edge_table *et, struct scene_mesh *m, uint32_t *vcount, uint32_t i, uint32_t j)
{
	uint64_t lo = i < j ? i : j, hi = i < j ? j : i;
	uint64_t key = (lo << 32) | hi;
	uint32_t h = (uint32_t)((key * 0x9E3779B97F4A7C15ull) >> 40) % et->cap;
	while (et->keys[h] != UINT64_MAX) {
		if (et->keys[h] == key)
			return et->vals[h];
		h = (h + 1) % et->cap;
	}
	uint32_t n = (*vcount)++;
	float *pn = &m->positions[n * 3];
	float len = 0;
	for (int k = 0; k < 3; k++) {
		pn[k] = 0.5f * (m->positions[i * 3 + (uint32_t)k] + m->positions[j * 3 + (uint32_t)k]);
		len += pn[k] * pn[k];
	}
	len = sqrtf(len);
	for (int k = 0; k < 3; k++)
		pn[k] /= len;
	et->keys[h] = key;
	et->vals[h] = n;
	return n;
}

void
meshgen_sphere(arena *a, struct scene_mesh *m, uint32_t level)
{
	if (level > 7)
		level = 7;
	uint32_t tris = 20u << (2 * level);
	/* Euler: V = T/2 + 2 for a closed genus-0 triangle mesh */
	uint32_t verts = tris / 2 + 2;
	mesh_alloc(a, m, "sphere", verts, tris);
	const float t = (1.0f + sqrtf(5.0f)) / 2.0f;
	const float ico[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
				  {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
				  {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
	static const uint32_t faces[20][3] = {
		{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11},
		{1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
		{3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9},
		{4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
	float len = sqrtf(1 + t * t);
	for (uint32_t v = 0; v < 12; v++)
		for (uint32_t k = 0; k < 3; k++)
			m->positions[v * 3 + k] = ico[v][k] / len;
	memcpy(m->indices, faces, sizeof(faces));
	uint32_t vcount = 12, tcount = 20;

	arena_temp tmp = arena_temp_begin(a);
	struct edge_table et;
	et.cap = verts * 2 + 1;
	et.keys = arena_push(a, uint64_t, et.cap);
	et.vals = arena_push(a, uint32_t, et.cap);
	uint32_t *next = arena_push(a, uint32_t, tris * 3u);
	for (uint32_t l = 0; l < level; l++) {
		memset(et.keys, 0xFF, sizeof(uint64_t) * et.cap);
		for (uint32_t f = 0; f < tcount; f++) {
			uint32_t *tri = &m->indices[f * 3];
			uint32_t ab = edge_mid(&et, m, &vcount, tri[0], tri[1]);
			uint32_t bc = edge_mid(&et, m, &vcount, tri[1], tri[2]);
			uint32_t ca = edge_mid(&et, m, &vcount, tri[2], tri[0]);
			uint32_t quad[12] = {tri[0], ab, ca, tri[1], bc, ab, tri[2], ca, bc, ab, bc, ca};
			memcpy(&next[f * 12], quad, sizeof(quad));
		}
		tcount *= 4;
		memcpy(m->indices, next, sizeof(uint32_t) * tcount * 3);
	}
	arena_temp_end(tmp);
	/* The temp scope released scratch pushed after the mesh arrays; the mesh
	 * arrays themselves were pushed before it began and stay. */
	memcpy(m->normals, m->positions, sizeof(float) * 3 * verts);
	mesh_compute_bounds(m);
}
