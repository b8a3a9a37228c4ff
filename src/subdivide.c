/* subdivide.c: Loop subdivision (see subdivide.h). */
#include "subdivide.h"

#include "err.h"
#include "mesh_load.h"

#include <math.h>
#include <string.h>

uint64_t
subdivide_bytes(uint64_t v, uint64_t t)
{
	uint64_t e = 3 * t; /* at most */
	uint64_t cap = 16;
	while (cap < 2 * e)
		cap *= 2;
	uint64_t out = (v + e) * 24 + 4 * t * 12;               /* positions, normals, indices */
	uint64_t scratch = cap * 12 + e * 44 + t * 12 + v * 56; /* table, edges, vertex sums */
	return out + scratch + (v + e) * 24 + 1024;              /* mesh_finish's accumulator */
}

struct edge {
	uint32_t a, b, faces;
	double opp[3]; /* sum of the vertices opposite the edge */
};

/* One level's scratch: the edge hash table, the edges, each face's three
 * edges, and per-vertex neighbour sums (all, and crease-only). */
struct loop_scratch {
	uint32_t cap; /* hash table slots, a power of two */
	uint64_t *keys;
	uint32_t *vals;
	struct edge *edges;
	uint32_t ne;
	uint32_t *fedge;
	double *sum, *bsum;
	uint32_t *val, *bval;
};

/* Every edge once (hashed by its sorted vertex pair), with its face count and
 * opposite-vertex sum; fedge[3f + j] is face f's edge from corner j. */
static void
find_edges(const struct scene_mesh *in, struct loop_scratch *s)
{
	const float *p = in->positions;
	uint32_t cap = s->cap;
	for (uint32_t f = 0; f < in->triangle_count; f++)
		for (uint32_t j = 0; j < 3; j++) {
			uint32_t i0 = in->indices[f * 3u + j], i1 = in->indices[f * 3u + (j + 1) % 3];
			uint32_t i2 = in->indices[f * 3u + (j + 2) % 3];
			uint64_t lo = i0 < i1 ? i0 : i1, hi = i0 < i1 ? i1 : i0;
			uint64_t key = (lo << 32) | hi;
			uint32_t h = (uint32_t)((key * 0x9E3779B97F4A7C15ull) >> 32) & (cap - 1);
			while (s->keys[h] != UINT64_MAX && s->keys[h] != key)
				h = (h + 1) & (cap - 1);
			if (s->keys[h] == UINT64_MAX) {
				s->keys[h] = key;
				s->vals[h] = s->ne;
				s->edges[s->ne].a = (uint32_t)lo;
				s->edges[s->ne].b = (uint32_t)hi;
				s->ne++;
			}
			struct edge *e = &s->edges[s->vals[h]];
			e->faces++;
			for (uint32_t k = 0; k < 3; k++)
				e->opp[k] += p[i2 * 3u + k];
			s->fedge[f * 3u + j] = s->vals[h];
		}
}

/* Edge points (after the old vertices in q), and the neighbour sums the
 * vertex points need. A crease (or boundary) edge is one without two faces. */
static void
edge_points(const struct scene_mesh *in, struct loop_scratch *s, float *q)
{
	const float *p = in->positions;
	uint32_t nv = in->vertex_count;
	for (uint32_t i = 0; i < s->ne; i++) {
		const struct edge *e = &s->edges[i];
		bool crease = e->faces != 2;
		for (uint32_t k = 0; k < 3; k++) {
			double pa = p[e->a * 3u + k], pb = p[e->b * 3u + k];
			double x = crease ? 0.5 * (pa + pb) : 0.375 * (pa + pb) + 0.125 * e->opp[k];
			q[(nv + i) * 3u + k] = (float)x;
			s->sum[e->a * 3u + k] += pb;
			s->sum[e->b * 3u + k] += pa;
			if (crease) {
				s->bsum[e->a * 3u + k] += pb;
				s->bsum[e->b * 3u + k] += pa;
			}
		}
		s->val[e->a]++;
		s->val[e->b]++;
		if (crease) {
			s->bval[e->a]++;
			s->bval[e->b]++;
		}
	}
}

/* The old vertices moved: Loop's beta weights inside, the crease rule where
 * exactly two crease edges meet; kept where other crease counts meet or
 * with fewer than three neighbours. */
static void
vertex_points(const struct scene_mesh *in, const struct loop_scratch *s, float *q)
{
	const float *p = in->positions;
	for (uint32_t v = 0; v < in->vertex_count; v++) {
		for (uint32_t k = 0; k < 3; k++) {
			double x = p[v * 3u + k];
			if (s->bval[v] == 0 && s->val[v] >= 3) {
				double n = s->val[v], c = 0.375 + 0.25 * cos(2.0 * M_PI / n);
				double beta = (0.625 - c * c) / n;
				x = (1.0 - n * beta) * x + beta * s->sum[v * 3u + k];
			} else if (s->bval[v] == 2) {
				x = 0.75 * x + 0.125 * s->bsum[v * 3u + k];
			}
			q[v * 3u + k] = (float)x;
		}
	}
}

static int
one_level(arena *a, const char *name, const struct scene_mesh *in, struct scene_mesh *out)
{
	uint32_t nv = in->vertex_count, nt = in->triangle_count;
	if ((uint64_t)nt * 4 > MESH_MAX_COUNT || (uint64_t)nv + 3ull * nt > MESH_MAX_COUNT)
		return err_input(name, 0, "subdivision would give more than %u triangles", MESH_MAX_COUNT);
	uint64_t need = subdivide_bytes(nv, nt);
	if (need > arena_left(a)) {
		err_input(name, 0, "subdividing %u triangles needs about %llu MiB, arena '%s' has %zu MiB left; raise --arena-mib",
			  nt, (unsigned long long)(need >> 20), a->name, arena_left(a) >> 20);
		return FAUST_EXIT_MEMORY;
	}
	struct loop_scratch s = {.cap = 16};
	while (s.cap < 6ull * nt)
		s.cap *= 2;
	memset(out, 0, sizeof(*out));
	memcpy(out->name, in->name, sizeof(out->name));
	/* final arrays first, sized for the most edges a triangle mesh can have */
	out->positions = arena_push(a, float, 3u * (nv + 3u * nt));
	out->indices = arena_push(a, uint32_t, 3u * 4u * nt);
	arena_temp tmp = arena_temp_begin(a);
	s.keys = arena_push(a, uint64_t, s.cap);
	s.vals = arena_push(a, uint32_t, s.cap);
	s.edges = arena_push(a, struct edge, 3u * nt);
	s.fedge = arena_push(a, uint32_t, 3u * nt);
	s.sum = arena_push(a, double, 3u * nv);
	s.bsum = arena_push(a, double, 3u * nv);
	s.val = arena_push(a, uint32_t, nv);
	s.bval = arena_push(a, uint32_t, nv);
	memset(s.keys, 0xFF, sizeof(uint64_t) * s.cap);
	find_edges(in, &s);
	edge_points(in, &s, out->positions);
	vertex_points(in, &s, out->positions);
	/* each face into four: three corners and the middle */
	for (uint32_t f = 0; f < nt; f++) {
		const uint32_t *t = &in->indices[f * 3u];
		uint32_t ab = nv + s.fedge[f * 3u], bc = nv + s.fedge[f * 3u + 1], ca = nv + s.fedge[f * 3u + 2];
		uint32_t quad[12] = {t[0], ab, ca, t[1], bc, ab, t[2], ca, bc, ab, bc, ca};
		memcpy(&out->indices[f * 12u], quad, sizeof(quad));
	}
	arena_temp_end(tmp);
	out->vertex_count = nv + s.ne;
	out->triangle_count = 4u * nt;
	out->normals = NULL;
	return mesh_finish(a, name, out, true);
}

int
subdivide_loop(arena *a, const char *name, const struct scene_mesh *in, uint32_t levels,
	       struct scene_mesh *out)
{
	arena_temp t = arena_temp_begin(a);
	struct scene_mesh cur = *in, next;
	if (levels == 0) {
		next = cur;
		next.positions = arena_push(a, float, 3u * cur.vertex_count);
		next.normals = arena_push(a, float, 3u * cur.vertex_count);
		next.indices = arena_push(a, uint32_t, 3u * cur.triangle_count);
		memcpy(next.positions, cur.positions, sizeof(float) * 3u * cur.vertex_count);
		memcpy(next.normals, cur.normals, sizeof(float) * 3u * cur.vertex_count);
		memcpy(next.indices, cur.indices, sizeof(uint32_t) * 3u * cur.triangle_count);
		cur = next;
	}
	for (uint32_t l = 0; l < levels; l++) {
		int r = one_level(a, name, &cur, &next);
		if (r) {
			arena_temp_end(t);
			return r;
		}
		cur = next;
	}
	mesh_keep(t, &cur);
	*out = cur;
	return 0;
}
