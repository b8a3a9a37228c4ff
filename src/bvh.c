/* bvh.c: binned-SAH BVH build, top level and refit (see bvh.h). */
#include "bvh.h"

#include "err.h"

#include <math.h>
#include <string.h>

/* >>boxes */
static void
box_empty(struct bvh_box *b)
{
	for (int k = 0; k < 3; k++) {
		b->lo[k] = INFINITY;
		b->hi[k] = -INFINITY;
	}
}

static void
box_grow(struct bvh_box *b, const struct bvh_box *x)
{
	for (int k = 0; k < 3; k++) {
		b->lo[k] = fminf(b->lo[k], x->lo[k]);
		b->hi[k] = fmaxf(b->hi[k], x->hi[k]);
	}
}

/* half the surface area: SAH costs only compare */
static float
box_area(const struct bvh_box *b)
{
	float d[3];
	for (int k = 0; k < 3; k++)
		d[k] = fmaxf(b->hi[k] - b->lo[k], 0.0f);
	return d[0] * d[1] + d[1] * d[2] + d[2] * d[0];
}

static void
set_bits(float *f, uint32_t x)
{
	memcpy(f, &x, sizeof(x));
}

static uint32_t
get_bits(const float *f)
{
	uint32_t x;
	memcpy(&x, f, sizeof(x));
	return x;
}

uint32_t
bvh_child(const struct BvhNode *node, int side)
{
	return get_bits(side ? &node->lo_r[3] : &node->lo_l[3]);
}

uint32_t
bvh_child_count(const struct BvhNode *node, int side)
{
	return get_bits(side ? &node->hi_r[3] : &node->hi_l[3]);
}

static void
node_set(struct BvhNode *n, int side, const struct bvh_box *b, uint32_t child, uint32_t count)
{
	float *lo = side ? n->lo_r : n->lo_l, *hi = side ? n->hi_r : n->hi_l;
	for (int k = 0; k < 3; k++) {
		lo[k] = b->lo[k];
		hi[k] = b->hi[k];
	}
	set_bits(&lo[3], child);
	set_bits(&hi[3], count);
}

/* the empty child of a one-leaf tree: a box at +inf no ray reaches */
static void
node_set_empty(struct BvhNode *n, int side)
{
	struct bvh_box far = {{INFINITY, INFINITY, INFINITY}, {INFINITY, INFINITY, INFINITY}};
	node_set(n, side, &far, 0, 0);
}

/* >>the builder: over prims with boxes and centroids, into nodes */
struct builder {
	const struct bvh_box *box;
	const float *cen;      /* 3 per prim */
	uint32_t *ord;         /* prim order, permuted into leaf order */
	struct BvhNode *nodes;
	uint32_t node_count;
	uint32_t leaf_max;
	uint32_t sah_depth;
	const uint32_t *roots; /* top level: leaf count = roots[instance] + 1; NULL: bottom level */
	uint32_t depth;
	double sah;            /* sum of area * cost over the tree (divided by the root's area at the end) */
};

struct task {
	uint32_t begin, end;
	uint32_t parent, side; /* parent UINT32_MAX: the root */
	uint32_t depth;        /* this node's level, the root's 1 */
	struct bvh_box box;
};

struct split {
	uint32_t mid;
	struct bvh_box l, r;
	float cost;            /* SAH of splitting, in the parent's area units */
};

static void
range_box(const struct builder *bd, uint32_t begin, uint32_t end, struct bvh_box *out)
{
	box_empty(out);
	for (uint32_t i = begin; i < end; i++)
		box_grow(out, &bd->box[bd->ord[i]]);
}

static uint32_t
bin_of(float c, float lo, float scale)
{
	float f = (c - lo) * scale;
	return f >= (float)(BVH_BINS - 1) ? BVH_BINS - 1 : f > 0 ? (uint32_t)f : 0;
}

/* The best binned SAH plane over the three axes; false if every centroid
 * shares one bin on every axis. */
static bool
sah_split(struct builder *bd, uint32_t begin, uint32_t end, struct split *sp)
{
	float clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
	for (uint32_t i = begin; i < end; i++) {
		const float *c = &bd->cen[bd->ord[i] * 3u];
		for (int k = 0; k < 3; k++) {
			clo[k] = fminf(clo[k], c[k]);
			chi[k] = fmaxf(chi[k], c[k]);
		}
	}
	float scale[3];
	struct bvh_box bins[3][BVH_BINS];
	uint32_t cnt[3][BVH_BINS];
	memset(cnt, 0, sizeof(cnt));
	for (int k = 0; k < 3; k++) {
		float ext = chi[k] - clo[k];
		scale[k] = ext > 0 ? (float)BVH_BINS / ext : 0.0f;
		for (int b = 0; b < BVH_BINS; b++)
			box_empty(&bins[k][b]);
	}
	for (uint32_t i = begin; i < end; i++) {
		uint32_t p = bd->ord[i];
		for (int k = 0; k < 3; k++) {
			uint32_t b = bin_of(bd->cen[p * 3u + (uint32_t)k], clo[k], scale[k]);
			cnt[k][b]++;
			box_grow(&bins[k][b], &bd->box[p]);
		}
	}
	int best_axis = -1;
	uint32_t best_bin = 0;
	sp->cost = INFINITY;
	for (int k = 0; k < 3; k++) {
		if (scale[k] == 0.0f)
			continue;
		/* right sweep, then each plane from the left */
		struct bvh_box racc[BVH_BINS], acc;
		uint32_t rcnt[BVH_BINS], c = 0;
		box_empty(&acc);
		for (int b = BVH_BINS - 1; b > 0; b--) {
			box_grow(&acc, &bins[k][b]);
			c += cnt[k][b];
			racc[b] = acc;
			rcnt[b] = c;
		}
		box_empty(&acc);
		c = 0;
		for (int b = 0; b < BVH_BINS - 1; b++) {
			box_grow(&acc, &bins[k][b]);
			c += cnt[k][b];
			if (c == 0 || rcnt[b + 1] == 0)
				continue;
			float cost = box_area(&acc) * (float)c + box_area(&racc[b + 1]) * (float)rcnt[b + 1];
			if (cost < sp->cost) {
				sp->cost = cost;
				sp->l = acc;
				sp->r = racc[b + 1];
				best_axis = k;
				best_bin = (uint32_t)b;
			}
		}
	}
	if (best_axis < 0)
		return false;
	uint32_t k = (uint32_t)best_axis, i = begin, j = end;
	while (i < j) {
		if (bin_of(bd->cen[bd->ord[i] * 3u + k], clo[k], scale[k]) <= best_bin) {
			i++;
		} else {
			uint32_t x = bd->ord[i];
			bd->ord[i] = bd->ord[--j];
			bd->ord[j] = x;
		}
	}
	sp->mid = i;
	return true;
}

/* Object median on the longest centroid axis (quickselect): halves the
 * range whatever the boxes, so deep subtrees stay within log2(n) levels. */
static void
median_split(struct builder *bd, uint32_t begin, uint32_t end, struct split *sp)
{
	float clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
	for (uint32_t i = begin; i < end; i++)
		for (int k = 0; k < 3; k++) {
			clo[k] = fminf(clo[k], bd->cen[bd->ord[i] * 3u + (uint32_t)k]);
			chi[k] = fmaxf(chi[k], bd->cen[bd->ord[i] * 3u + (uint32_t)k]);
		}
	uint32_t k = 0;
	for (uint32_t a = 1; a < 3; a++)
		if (chi[a] - clo[a] > chi[k] - clo[k])
			k = a;
	uint32_t mid = begin + (end - begin) / 2, lo = begin, hi = end - 1;
	while (lo < hi) {
		float pivot = bd->cen[bd->ord[lo + (hi - lo) / 2] * 3u + k];
		uint32_t i = lo, j = hi;
		while (i <= j) {
			while (bd->cen[bd->ord[i] * 3u + k] < pivot)
				i++;
			while (bd->cen[bd->ord[j] * 3u + k] > pivot)
				j--;
			if (i <= j) {
				uint32_t x = bd->ord[i];
				bd->ord[i] = bd->ord[j];
				bd->ord[j] = x;
				i++;
				if (j == 0)
					break;
				j--;
			}
		}
		if (mid <= j)
			hi = j;
		else if (mid >= i)
			lo = i;
		else
			break;
	}
	sp->mid = mid;
	range_box(bd, begin, mid, &sp->l);
	range_box(bd, mid, end, &sp->r);
	sp->cost = box_area(&sp->l) * (float)(mid - begin) + box_area(&sp->r) * (float)(end - mid);
}

/* Writes a leaf of [begin, end) into its parent's side (a root leaf gets a
 * node of its own, with an empty sibling). */
static void
emit_leaf(struct builder *bd, const struct task *t)
{
	uint32_t child = t->begin, count = t->end - t->begin;
	if (bd->roots) {
		child = bd->ord[t->begin]; /* top level: one instance a leaf */
		count = bd->roots[child] + 1;
	}
	uint32_t parent = t->parent, side = t->side;
	if (parent == UINT32_MAX) {
		parent = bd->node_count++;
		node_set_empty(&bd->nodes[parent], 1);
		side = 0;
		bd->depth = 1;
	}
	node_set(&bd->nodes[parent], (int)side, &t->box, child, count);
	bd->sah += (double)box_area(&t->box) * (double)(t->end - t->begin);
}

/* Depth first, left child first: the left child lands right after its parent. */
static void
build_tree(struct builder *bd, uint32_t n, struct task *stack)
{
	uint32_t sp = 0;
	stack[sp] = (struct task){0, n, UINT32_MAX, 0, 1, {{0}, {0}}};
	range_box(bd, 0, n, &stack[sp].box);
	sp++;
	while (sp > 0) {
		struct task t = stack[--sp];
		uint32_t count = t.end - t.begin;
		struct split s;
		bool ok = count > 1;
		if (ok && t.depth < bd->sah_depth)
			ok = sah_split(bd, t.begin, t.end, &s);
		else if (ok)
			median_split(bd, t.begin, t.end, &s);
		if (!ok && count > bd->leaf_max) {
			median_split(bd, t.begin, t.end, &s); /* one bin on every axis: halve the list */
			ok = true;
		}
		/* SAH: a leaf costs count tests over the node's area; a split one
		 * node visit plus its children's tests */
		if (ok && count <= bd->leaf_max &&
		    s.cost + BVH_COST_NODE * box_area(&t.box) >= (float)count * box_area(&t.box))
			ok = false;
		if (!ok) {
			emit_leaf(bd, &t);
			continue;
		}
		uint32_t k = bd->node_count++;
		if (t.parent != UINT32_MAX)
			node_set(&bd->nodes[t.parent], (int)t.side, &t.box, k, 0);
		if (t.depth > bd->depth)
			bd->depth = t.depth;
		bd->sah += (double)BVH_COST_NODE * (double)box_area(&t.box);
		node_set(&bd->nodes[k], 0, &s.l, 0, 0);
		node_set(&bd->nodes[k], 1, &s.r, 0, 0);
		stack[sp++] = (struct task){s.mid, t.end, k, 1, t.depth + 1, s.r};
		stack[sp++] = (struct task){t.begin, s.mid, k, 0, t.depth + 1, s.l};
	}
}

/* >>bottom level */
static void
tri_prims(const struct scene_mesh *m, struct bvh_box *box, float *cen, uint32_t *ord)
{
	for (uint32_t t = 0; t < m->triangle_count; t++) {
		box_empty(&box[t]);
		for (uint32_t j = 0; j < 3; j++) {
			const float *p = &m->positions[m->indices[t * 3u + j] * 3u];
			struct bvh_box pt = {{p[0], p[1], p[2]}, {p[0], p[1], p[2]}};
			box_grow(&box[t], &pt);
		}
		for (uint32_t k = 0; k < 3; k++)
			cen[t * 3u + k] = 0.5f * (box[t].lo[k] + box[t].hi[k]);
		ord[t] = t;
	}
}

static void
tri_records(const struct scene_mesh *m, const uint32_t *ord, struct BvhTri *out)
{
	for (uint32_t i = 0; i < m->triangle_count; i++) {
		const uint32_t *tri = &m->indices[ord[i] * 3u];
		const float *p0 = &m->positions[tri[0] * 3u], *p1 = &m->positions[tri[1] * 3u],
			    *p2 = &m->positions[tri[2] * 3u];
		struct BvhTri *r = &out[i];
		memset(r, 0, sizeof(*r));
		for (int k = 0; k < 3; k++) {
			r->v0[k] = p0[k];
			r->e1[k] = p1[k] - p0[k];
			r->e2[k] = p2[k] - p0[k];
		}
		set_bits(&r->v0[3], ord[i]);
	}
}

/* Moves [*p, *p + bytes) down to at (16-aligned); returns the end. */
static uint8_t *
slide_down(uint8_t *at, void **p, size_t bytes)
{
	at = (uint8_t *)(((uintptr_t)at + 15u) & ~(uintptr_t)15u);
	if (*p != at)
		memmove(at, *p, bytes);
	*p = at;
	return at + bytes;
}

int
bvh_build(struct bvh *b, arena *a, const struct scene *s)
{
	memset(b, 0, sizeof(*b));
	uint64_t total = 0, cap = 0, largest = 0;
	for (uint32_t i = 0; i < s->mesh_count; i++) {
		uint32_t n = s->meshes[i].triangle_count;
		total += n;
		cap += n > 1 ? n - 1 : 1; /* inner nodes of a tree whose leaves hold >= 1 triangle */
		largest = n > largest ? n : largest;
	}
	if (total > (1u << 31))
		return err_fail(FAUST_EXIT_INPUT, "scene has %llu triangles: the compute tracer's BVH takes 2^31",
				(unsigned long long)total);
	arena_temp tmp = arena_temp_begin(a);
	b->mesh = arena_try_push(a, sizeof(struct bvh_mesh), s->mesh_count ? s->mesh_count : 1, 16);
	b->tris = arena_try_push(a, sizeof(struct BvhTri), total ? total : 1, 16);
	b->nodes = arena_try_push(a, sizeof(struct BvhNode), cap ? cap : 1, 16);
	struct bvh_box *box = arena_try_push(a, sizeof(struct bvh_box), largest ? largest : 1, 16);
	float *cen = arena_try_push(a, 3 * sizeof(float), largest ? largest : 1, 16);
	uint32_t *ord = arena_try_push(a, sizeof(uint32_t), largest ? largest : 1, 16);
	struct task *stack = arena_try_push(a, sizeof(struct task), largest ? largest : 1, 16);
	if (!b->mesh || !b->tris || !b->nodes || !box || !cen || !ord || !stack) {
		arena_temp_end(tmp);
		return err_fail(FAUST_EXIT_MEMORY,
				"compute tracer: no arena room for the BVH of %llu triangles (%llu bytes); raise --arena-mib",
				(unsigned long long)total,
				(unsigned long long)(total * (sizeof(struct BvhTri) + sizeof(struct BvhNode) + 64)));
	}
	uint32_t tri_base = 0;
	for (uint32_t i = 0; i < s->mesh_count; i++) {
		const struct scene_mesh *m = &s->meshes[i];
		struct builder bd = {box, cen, ord, b->nodes + b->node_count, 0, BVH_LEAF_MAX, BVH_SAH_DEPTH,
				     NULL, 0, 0.0};
		struct bvh_mesh *bm = &b->mesh[i];
		bm->root = b->node_count;
		if (m->triangle_count == 0) {
			node_set_empty(&bd.nodes[0], 0);
			node_set_empty(&bd.nodes[0], 1);
			bd.node_count = 1;
		} else {
			tri_prims(m, box, cen, ord);
			build_tree(&bd, m->triangle_count, stack);
			tri_records(m, ord, b->tris + tri_base);
			struct bvh_box root;
			range_box(&bd, 0, m->triangle_count, &root);
			float ra = box_area(&root);
			bm->sah = ra > 0 ? (float)(bd.sah / (double)ra) : 0.0f;
		}
		/* leaves point at mesh-relative triangles: make them global */
		for (uint32_t k = 0; k < bd.node_count; k++)
			for (int side = 0; side < 2; side++)
				if (bvh_child_count(&bd.nodes[k], side) != 0)
					set_bits(side ? &bd.nodes[k].lo_r[3] : &bd.nodes[k].lo_l[3],
						 bvh_child(&bd.nodes[k], side) + tri_base);
				else if (bvh_child(&bd.nodes[k], side) != 0)
					set_bits(side ? &bd.nodes[k].lo_r[3] : &bd.nodes[k].lo_l[3],
						 bvh_child(&bd.nodes[k], side) + bm->root);
		bm->node_count = bd.node_count;
		bm->depth = bd.depth;
		b->node_count += bd.node_count;
		b->depth = bd.depth > b->depth ? bd.depth : b->depth;
		tri_base += m->triangle_count;
	}
	b->tri_count = tri_base;
	/* keep the results, release the scratch and the nodes' unused tail */
	uint8_t *at = a->base + tmp.pos;
	at = slide_down(at, (void **)&b->mesh, sizeof(struct bvh_mesh) * s->mesh_count);
	at = slide_down(at, (void **)&b->tris, sizeof(struct BvhTri) * b->tri_count);
	at = slide_down(at, (void **)&b->nodes, sizeof(struct BvhNode) * b->node_count);
	size_t end = (size_t)(at - a->base);
#ifdef FAUST_POISON
	if (a->pos > end)
		memset(a->base + end, 0xA5, a->pos - end);
#endif
	a->pos = end;
	return 0;
}

/* >>top level */
uint32_t
bvh_top_node_count(uint32_t n)
{
	return n > 1 ? n - 1 : 1;
}

uint32_t
bvh_top_depth(uint32_t n)
{
	uint32_t log2n = 0;
	while (log2n < 32 && (1ull << log2n) < n)
		log2n++;
	uint32_t d = BVH_TOP_SAH_DEPTH + log2n;
	return n > 1 && n - 1 < d ? n - 1 : (n > 1 ? d : 1);
}

void
bvh_instance_box(const struct scene_mesh *m, const float model[16], struct bvh_box *out)
{
	box_empty(out);
	for (int c = 0; c < 8; c++) {
		float p[3] = {(c & 1) ? m->bounds_max[0] : m->bounds_min[0], (c & 2) ? m->bounds_max[1] : m->bounds_min[1],
			      (c & 4) ? m->bounds_max[2] : m->bounds_min[2]};
		struct bvh_box w;
		for (int r = 0; r < 3; r++) {
			w.lo[r] = model[12 + r] + model[r] * p[0] + model[4 + r] * p[1] + model[8 + r] * p[2];
			w.hi[r] = w.lo[r];
		}
		box_grow(out, &w);
	}
}

void
bvh_top_build(struct BvhNode *out, const struct bvh_box *boxes, const uint32_t *roots, uint32_t n, arena *scratch)
{
	if (n == 0) {
		node_set_empty(&out[0], 0);
		node_set_empty(&out[0], 1);
		return;
	}
	arena_temp tmp = arena_temp_begin(scratch);
	float *cen = arena_push(scratch, float, 3u * (size_t)n);
	uint32_t *ord = arena_push(scratch, uint32_t, n);
	struct task *stack = arena_push(scratch, struct task, n);
	for (uint32_t i = 0; i < n; i++) {
		for (int k = 0; k < 3; k++)
			cen[i * 3u + (uint32_t)k] = 0.5f * (boxes[i].lo[k] + boxes[i].hi[k]);
		ord[i] = i;
	}
	struct builder bd = {boxes, cen, ord, out, 0, 1, BVH_TOP_SAH_DEPTH, roots, 0, 0.0};
	build_tree(&bd, n, stack);
	arena_temp_end(tmp);
}

void
bvh_top_refit(struct BvhNode *nodes, uint32_t n, const struct bvh_box *boxes)
{
	if (n == 0)
		return;
	/* children come after their parents: go backwards */
	for (uint32_t k = bvh_top_node_count(n); k-- > 0;)
		for (int side = 0; side < 2; side++) {
			uint32_t child = bvh_child(&nodes[k], side), count = bvh_child_count(&nodes[k], side);
			struct bvh_box b;
			if (count != 0) {
				b = boxes[child];
			} else if (child != 0) {
				const struct BvhNode *c = &nodes[child];
				for (int a = 0; a < 3; a++) {
					b.lo[a] = fminf(c->lo_l[a], c->lo_r[a]);
					b.hi[a] = fmaxf(c->hi_l[a], c->hi_r[a]);
				}
			} else {
				continue; /* empty */
			}
			node_set(&nodes[k], side, &b, child, count);
		}
}
