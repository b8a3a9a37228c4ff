/* mesh_order.c: Morton order of triangles, first-use order of vertices
 * (see mesh_order.h). */
#include "mesh_order.h"

#include "bvh.h"

#include "err.h"

#include <math.h>
#include <string.h>

uint32_t
mesh_order_spread10(uint32_t x)
{
	x &= 0x3FFu;
	x = (x | (x << 16)) & 0x030000FFu;
	x = (x | (x << 8)) & 0x0300F00Fu;
	x = (x | (x << 4)) & 0x030C30C3u;
	x = (x | (x << 2)) & 0x09249249u;
	return x;
}

/* Triangles in the order ord; vertices renumbered by first use, unused
 * ones dropped. idx (3 per triangle), remap (per vertex) and attr (3 floats
 * per vertex) are scratch. */
static void
apply_order(struct scene_mesh *m, const uint32_t *ord, uint32_t *idx, uint32_t *remap, float *attr)
{
	uint32_t nt = m->triangle_count, nv = m->vertex_count;
	/* vertices in the order the sorted triangles first use them */
	memset(remap, 0xFF, sizeof(uint32_t) * nv);
	uint32_t used = 0;
	for (uint32_t t = 0; t < nt; t++)
		for (uint32_t j = 0; j < 3; j++) {
			uint32_t v = m->indices[ord[t] * 3u + j];
			if (remap[v] == UINT32_MAX)
				remap[v] = used++;
			idx[t * 3u + j] = remap[v];
		}
	memcpy(m->indices, idx, sizeof(uint32_t) * 3u * nt);
	float *arrays[2] = {m->positions, m->normals};
	for (int i = 0; i < 2; i++) {
		if (!arrays[i])
			continue;
		for (uint32_t v = 0; v < nv; v++)
			if (remap[v] != UINT32_MAX)
				memcpy(&attr[remap[v] * 3u], &arrays[i][v * 3u], sizeof(float) * 3);
		memcpy(arrays[i], attr, sizeof(float) * 3u * used);
	}
	m->vertex_count = used;
}

/* apply_order's scratch for m, pushed after whatever the caller pushed. */
struct order_scratch {
	uint32_t *idx, *remap;
	float *attr;
};

static bool
scratch_push(arena *a, const struct scene_mesh *m, struct order_scratch *s)
{
	s->idx = arena_try_push(a, sizeof(uint32_t), 3u * (size_t)m->triangle_count, 16);
	s->remap = arena_try_push(a, sizeof(uint32_t), m->vertex_count, 16);
	s->attr = arena_try_push(a, sizeof(float), 3u * (size_t)m->vertex_count, 16);
	return s->idx && s->remap && s->attr;
}

/* What both orders share: apply_order's scratch and the method's own in one
 * temp scope, the triangle order from order() (NULL: its scratch does not
 * fit), then the mesh rewritten in that order. */
static int
reorder(arena *a, struct scene_mesh *m, const uint32_t *(*order)(arena *a, const struct scene_mesh *m))
{
	if (m->triangle_count == 0)
		return 0;
	arena_temp tmp = arena_temp_begin(a);
	struct order_scratch sc;
	const uint32_t *ord = scratch_push(a, m, &sc) ? order(a, m) : NULL;
	if (!ord) {
		arena_temp_end(tmp);
		return err_fail(FAUST_EXIT_MEMORY, "mesh '%s': no arena room to reorder %u triangles; raise --arena-mib",
				m->name, m->triangle_count);
	}
	apply_order(m, ord, sc.idx, sc.remap, sc.attr);
	arena_temp_end(tmp);
	return 0;
}

/* Axis k of triangle t's centroid. */
static float
centroid(const struct scene_mesh *m, uint32_t t, uint32_t k)
{
	const uint32_t *tri = &m->indices[t * 3u];
	return (m->positions[tri[0] * 3u + k] + m->positions[tri[1] * 3u + k] + m->positions[tri[2] * 3u + k]) /
	       3.0f;
}

/* LSD radix sort of ord by 30-bit keys, stable, 10 bits a pass; returns the
 * sorted order (ord or ord2: the buffers swap each pass). */
static uint32_t *
radix_sort(uint32_t nt, uint32_t *key, uint32_t *key2, uint32_t *ord, uint32_t *ord2)
{
	uint32_t count[1024];
	for (uint32_t shift = 0; shift < 30; shift += 10) {
		memset(count, 0, sizeof(count));
		for (uint32_t t = 0; t < nt; t++)
			count[(key[t] >> shift) & 1023u]++;
		uint32_t sum = 0;
		for (uint32_t b = 0; b < 1024; b++) {
			uint32_t c = count[b];
			count[b] = sum;
			sum += c;
		}
		for (uint32_t t = 0; t < nt; t++) {
			uint32_t d = count[(key[t] >> shift) & 1023u]++;
			key2[d] = key[t];
			ord2[d] = ord[t];
		}
		uint32_t *x = key;
		key = key2;
		key2 = x;
		x = ord;
		ord = ord2;
		ord2 = x;
	}
	return ord;
}

/* Triangles by the Morton code of their centroid. */
static const uint32_t *
morton_order(arena *a, const struct scene_mesh *m)
{
	uint32_t nt = m->triangle_count;
	uint32_t *key = arena_try_push(a, sizeof(uint32_t), nt, 16);
	uint32_t *key2 = arena_try_push(a, sizeof(uint32_t), nt, 16);
	uint32_t *ord = arena_try_push(a, sizeof(uint32_t), nt, 16);
	uint32_t *ord2 = arena_try_push(a, sizeof(uint32_t), nt, 16);
	if (!key || !key2 || !ord || !ord2)
		return NULL;
	/* centroid bounds, so the 1024 cells per axis span the mesh */
	float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
	for (uint32_t t = 0; t < nt; t++)
		for (uint32_t k = 0; k < 3; k++) {
			float c = centroid(m, t, k);
			lo[k] = fminf(lo[k], c);
			hi[k] = fmaxf(hi[k], c);
		}
	for (uint32_t t = 0; t < nt; t++) {
		uint32_t code = 0;
		for (uint32_t k = 0; k < 3; k++) {
			float ext = hi[k] - lo[k];
			float f = ext > 0 ? (centroid(m, t, k) - lo[k]) / ext : 0.0f;
			/* positions are finite (mesh_finish), still clamp: f may be NaN
			 * only if ext overflowed to inf */
			uint32_t q = f > 0 ? (f >= 1 ? 1023u : (uint32_t)(f * 1023.0f)) : 0u;
			code |= mesh_order_spread10(q) << (2 - k);
		}
		key[t] = code;
		ord[t] = t;
	}
	return radix_sort(nt, key, key2, ord, ord2);
}

int
mesh_order_morton(arena *a, struct scene_mesh *m)
{
	return reorder(a, m, morton_order);
}

/* ---- leaf order of a binned SAH BVH ---- */

#define SAH_BINS 16
#define SAH_LEAF 4

struct range {
	uint32_t begin, end;
};

/* The triangles' boxes and centroids, and their order as the tree splits it. */
struct sah {
	const struct bvh_box *box;
	const float *cen;
	uint32_t *ord;
};

/* A node's centroid bounds on each axis. */
struct split {
	float clo[3], ext[3];
	uint32_t axis, bin; /* the best plane: bins 0..bin to the left */
	bool found;
};

/* The bin of triangle t's centroid on axis k: the one formula binning and partitioning share. */
static uint32_t
bin_of(const struct sah *s, const struct split *sp, uint32_t t, uint32_t k)
{
	float f = (s->cen[t * 3u + k] - sp->clo[k]) / sp->ext[k] * SAH_BINS;
	return f >= SAH_BINS - 1 ? SAH_BINS - 1 : (uint32_t)f;
}

/* The cheapest of axis k's SAH_BINS - 1 planes, if cheaper than sp's so far. */
static void
best_plane(const struct sah *s, struct range r, uint32_t k, struct split *sp, float *best)
{
	struct bvh_box bb[SAH_BINS];
	uint32_t cnt[SAH_BINS] = {0};
	for (int b = 0; b < SAH_BINS; b++)
		bvh_box_empty(&bb[b]);
	for (uint32_t i = r.begin; i < r.end; i++) {
		uint32_t b = bin_of(s, sp, s->ord[i], k);
		cnt[b]++;
		bvh_box_grow(&bb[b], &s->box[s->ord[i]]);
	}
	/* sweep from the right, then evaluate each plane from the left */
	float right_area[SAH_BINS];
	uint32_t right_cnt[SAH_BINS];
	struct bvh_box acc;
	bvh_box_empty(&acc);
	uint32_t c = 0;
	for (int b = SAH_BINS - 1; b > 0; b--) {
		bvh_box_grow(&acc, &bb[b]);
		c += cnt[b];
		right_area[b] = bvh_box_area(&acc);
		right_cnt[b] = c;
	}
	bvh_box_empty(&acc);
	c = 0;
	for (int b = 0; b < SAH_BINS - 1; b++) {
		bvh_box_grow(&acc, &bb[b]);
		c += cnt[b];
		if (c == 0 || right_cnt[b + 1] == 0)
			continue;
		float cost = bvh_box_area(&acc) * (float)c + right_area[b + 1] * (float)right_cnt[b + 1];
		if (cost < *best) {
			*best = cost;
			sp->found = true;
			sp->axis = k;
			sp->bin = (uint32_t)b;
		}
	}
}

/* Splits r at its best SAH plane (or in the middle of the list when every
 * centroid falls in one bin); returns the first index of the right child. */
static uint32_t
split_range(const struct sah *s, struct range r)
{
	uint32_t n = r.end - r.begin;
	struct split sp = {.found = false};
	float chi[3] = {-INFINITY, -INFINITY, -INFINITY};
	for (uint32_t k = 0; k < 3; k++)
		sp.clo[k] = INFINITY;
	for (uint32_t i = r.begin; i < r.end; i++)
		for (uint32_t k = 0; k < 3; k++) {
			sp.clo[k] = fminf(sp.clo[k], s->cen[s->ord[i] * 3u + k]);
			chi[k] = fmaxf(chi[k], s->cen[s->ord[i] * 3u + k]);
		}
	float best = INFINITY;
	for (uint32_t k = 0; k < 3; k++) {
		sp.ext[k] = chi[k] - sp.clo[k];
		if (sp.ext[k] > 0)
			best_plane(s, r, k, &sp, &best);
	}
	if (!sp.found)
		return r.begin + n / 2; /* all centroids in one bin: split the list */
	uint32_t i = r.begin, j = r.end;
	while (i < j) {
		if (bin_of(s, &sp, s->ord[i], sp.axis) <= sp.bin) {
			i++;
		} else {
			uint32_t x = s->ord[i];
			s->ord[i] = s->ord[--j];
			s->ord[j] = x;
		}
	}
	return i == r.begin || i == r.end ? r.begin + n / 2 : i;
}

/* Triangles in the leaf order of a binned SAH tree. */
static const uint32_t *
sah_order(arena *a, const struct scene_mesh *m)
{
	uint32_t nt = m->triangle_count;
	struct bvh_box *box = arena_try_push(a, sizeof(struct bvh_box), nt, 16);
	float *cen = arena_try_push(a, sizeof(float), 3u * (size_t)nt, 16);
	uint32_t *ord = arena_try_push(a, sizeof(uint32_t), nt, 16);
	struct range *stack = arena_try_push(a, sizeof(struct range), nt, 16);
	if (!box || !cen || !ord || !stack)
		return NULL;
	for (uint32_t t = 0; t < nt; t++) {
		bvh_box_empty(&box[t]);
		for (uint32_t j = 0; j < 3; j++) {
			const float *p = &m->positions[m->indices[t * 3u + j] * 3u];
			struct bvh_box pt = {{p[0], p[1], p[2]}, {p[0], p[1], p[2]}};
			bvh_box_grow(&box[t], &pt);
		}
		for (uint32_t k = 0; k < 3; k++)
			cen[t * 3u + k] = 0.5f * (box[t].lo[k] + box[t].hi[k]);
		ord[t] = t;
	}
	const struct sah s = {box, cen, ord};
	/* depth first, left child first: leaves come out in tree order */
	uint32_t sp = 0;
	stack[sp++] = (struct range){0, nt};
	while (sp > 0) {
		struct range r = stack[--sp];
		if (r.end - r.begin <= SAH_LEAF)
			continue;
		uint32_t mid = split_range(&s, r);
		stack[sp++] = (struct range){mid, r.end};
		stack[sp++] = (struct range){r.begin, mid};
	}
	return ord;
}

int
mesh_order_sah(arena *a, struct scene_mesh *m)
{
	return reorder(a, m, sah_order);
}
