/* bvh.c: binned-SAH BVH build, top level and refit (see bvh.h). */
#include "bvh.h"

#include "err.h"

#include <math.h>
#include <string.h>

/* >>boxes. Plain comparisons, not fminf/fmaxf: those are calls into libm
 * here (NaN rules), and the build's inner loops are min/max; the inputs
 * are finite (mesh_finish checks). */
static inline float
fmin_(float a, float b)
{
	return a < b ? a : b;
}

static inline float
fmax_(float a, float b)
{
	return a > b ? a : b;
}

void
bvh_box_empty(struct bvh_box *b)
{
	for (int k = 0; k < 3; k++) {
		b->lo[k] = INFINITY;
		b->hi[k] = -INFINITY;
	}
}

void
bvh_box_grow(struct bvh_box *b, const struct bvh_box *x)
{
	for (int k = 0; k < 3; k++) {
		b->lo[k] = fmin_(b->lo[k], x->lo[k]);
		b->hi[k] = fmax_(b->hi[k], x->hi[k]);
	}
}

float
bvh_box_area(const struct bvh_box *b)
{
	float d[3];
	for (int k = 0; k < 3; k++)
		d[k] = fmax_(b->hi[k] - b->lo[k], 0.0f);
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
	const uint32_t *roots; /* top level: leaf count = roots[prim] + 1; NULL: bottom level */
	const uint32_t *ids;   /* top level: leaf child = ids[prim] (an instance, or BVH_ANY_INSTANCE) */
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
	bvh_box_empty(out);
	for (uint32_t i = begin; i < end; i++)
		bvh_box_grow(out, &bd->box[bd->ord[i]]);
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
			clo[k] = fmin_(clo[k], c[k]);
			chi[k] = fmax_(chi[k], c[k]);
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
			bvh_box_empty(&bins[k][b]);
	}
	for (uint32_t i = begin; i < end; i++) {
		uint32_t p = bd->ord[i];
		for (int k = 0; k < 3; k++) {
			uint32_t b = bin_of(bd->cen[p * 3u + (uint32_t)k], clo[k], scale[k]);
			cnt[k][b]++;
			bvh_box_grow(&bins[k][b], &bd->box[p]);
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
		bvh_box_empty(&acc);
		for (int b = BVH_BINS - 1; b > 0; b--) {
			bvh_box_grow(&acc, &bins[k][b]);
			c += cnt[k][b];
			racc[b] = acc;
			rcnt[b] = c;
		}
		bvh_box_empty(&acc);
		c = 0;
		for (int b = 0; b < BVH_BINS - 1; b++) {
			bvh_box_grow(&acc, &bins[k][b]);
			c += cnt[k][b];
			if (c == 0 || rcnt[b + 1] == 0)
				continue;
			float cost = bvh_box_area(&acc) * (float)c + bvh_box_area(&racc[b + 1]) * (float)rcnt[b + 1];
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
			clo[k] = fmin_(clo[k], bd->cen[bd->ord[i] * 3u + (uint32_t)k]);
			chi[k] = fmax_(chi[k], bd->cen[bd->ord[i] * 3u + (uint32_t)k]);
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
	sp->cost = bvh_box_area(&sp->l) * (float)(mid - begin) + bvh_box_area(&sp->r) * (float)(end - mid);
}

/* Writes a leaf of [begin, end) into its parent's side (a root leaf gets a
 * node of its own, with an empty sibling). */
static void
emit_leaf(struct builder *bd, const struct task *t)
{
	uint32_t child = t->begin, count = t->end - t->begin;
	if (bd->roots) {
		uint32_t prim = bd->ord[t->begin]; /* top level: one instance a leaf */
		child = bd->ids[prim];
		count = bd->roots[prim] + 1;
	}
	uint32_t parent = t->parent, side = t->side;
	if (parent == UINT32_MAX) {
		parent = bd->node_count++;
		node_set_empty(&bd->nodes[parent], 1);
		side = 0;
		bd->depth = 1;
	}
	node_set(&bd->nodes[parent], (int)side, &t->box, child, count);
	bd->sah += (double)bvh_box_area(&t->box) * (double)(t->end - t->begin);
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
		    s.cost + BVH_COST_NODE * bvh_box_area(&t.box) >= (float)count * bvh_box_area(&t.box))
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
		bd->sah += (double)BVH_COST_NODE * (double)bvh_box_area(&t.box);
		node_set(&bd->nodes[k], 0, &s.l, 0, 0);
		node_set(&bd->nodes[k], 1, &s.r, 0, 0);
		stack[sp++] = (struct task){s.mid, t.end, k, 1, t.depth + 1, s.r};
		stack[sp++] = (struct task){t.begin, s.mid, k, 0, t.depth + 1, s.l};
	}
}

/* >>bottom level */
/* Triangle t's box and centroid from three positions. */
static void
tri_prim(const float *p0, const float *p1, const float *p2, struct bvh_box *box, float *cen)
{
	const float *p[3] = {p0, p1, p2};
	bvh_box_empty(box);
	for (int j = 0; j < 3; j++) {
		struct bvh_box pt = {{p[j][0], p[j][1], p[j][2]}, {p[j][0], p[j][1], p[j][2]}};
		bvh_box_grow(box, &pt);
	}
	for (int k = 0; k < 3; k++)
		cen[k] = 0.5f * (box->lo[k] + box->hi[k]);
}

static void
tri_record(const float *p0, const float *p1, const float *p2, uint32_t prim, uint32_t inst, struct BvhTri *r)
{
	memset(r, 0, sizeof(*r));
	for (int k = 0; k < 3; k++) {
		r->v0[k] = p0[k];
		r->e1[k] = p1[k] - p0[k];
		r->e2[k] = p2[k] - p0[k];
	}
	set_bits(&r->v0[3], prim);
	set_bits(&r->e1[3], inst);
}

/* The triangles one tree is built over: a mesh in object space, or the
 * flattened static instances in world space (triangle t: corners
 * world[3t..3t+2], mesh triangle prim[t] of instance inst[t]). */
struct tri_source {
	const struct scene *s;
	int32_t mesh;          /* >= 0: this mesh; -1: the static world */
	float (*world)[3];
	const uint32_t *prim, *inst;
	uint32_t count;
};

static void
source_corners(const struct tri_source *src, uint32_t t, uint32_t *prim, uint32_t *inst, const float *p[3])
{
	if (src->mesh >= 0) {
		const struct scene_mesh *m = &src->s->meshes[src->mesh];
		for (int j = 0; j < 3; j++)
			p[j] = &m->positions[m->indices[t * 3u + (uint32_t)j] * 3u];
		*prim = t;
		*inst = BVH_ANY_INSTANCE;
		return;
	}
	for (int j = 0; j < 3; j++)
		p[j] = src->world[t * 3u + (uint32_t)j];
	*prim = src->prim[t];
	*inst = src->inst[t];
}

/* Builds one tree over src into nodes (from index node_base) and tris
 * (from tri_base); returns its node count and depth. */
static void
build_source(const struct tri_source *src, struct bvh_box *box, float *cen, uint32_t *ord, struct task *stack,
	     struct BvhNode *nodes, uint32_t node_base, struct BvhTri *tris, uint32_t tri_base, struct bvh_mesh *out)
{
	struct builder bd = {box, cen, ord, nodes + node_base, 0, BVH_LEAF_MAX, BVH_SAH_DEPTH, NULL, NULL, 0, 0.0};
	out->root = node_base;
	out->sah = 0;
	if (src->count == 0) {
		node_set_empty(&bd.nodes[0], 0);
		node_set_empty(&bd.nodes[0], 1);
		bd.node_count = 1;
	} else {
		for (uint32_t t = 0; t < src->count; t++) {
			uint32_t prim, inst;
			const float *p[3];
			source_corners(src, t, &prim, &inst, p);
			tri_prim(p[0], p[1], p[2], &box[t], &cen[t * 3u]);
			ord[t] = t;
		}
		build_tree(&bd, src->count, stack);
		for (uint32_t i = 0; i < src->count; i++) {
			uint32_t prim, inst;
			const float *p[3];
			source_corners(src, ord[i], &prim, &inst, p);
			tri_record(p[0], p[1], p[2], prim, inst, &tris[tri_base + i]);
		}
		struct bvh_box root;
		range_box(&bd, 0, src->count, &root);
		float ra = bvh_box_area(&root);
		out->sah = ra > 0 ? (float)(bd.sah / (double)ra) : 0.0f;
		out->box = root;
	}
	/* leaves point at tree-relative triangles, inner children at
	 * tree-relative nodes: make both global (an empty child stays 0) */
	for (uint32_t k = 0; k < bd.node_count; k++)
		for (int side = 0; side < 2; side++) {
			uint32_t child = bvh_child(&bd.nodes[k], side), count = bvh_child_count(&bd.nodes[k], side);
			float *w = side ? &bd.nodes[k].lo_r[3] : &bd.nodes[k].lo_l[3];
			if (count != 0)
				set_bits(w, child + tri_base);
			else if (child != 0)
				set_bits(w, child + node_base);
		}
	out->node_count = bd.node_count;
	out->depth = bd.depth;
}

/* Which instances go into the static world tree: those that never move,
 * unless their mesh is big and instanced again (the copies would cost more
 * memory than the second level saves). */
static uint32_t
choose_flat(const struct scene *s, bool *flat, bool *mesh_tree)
{
	uint32_t world = 0;
	for (uint32_t i = 0; i < s->instance_count; i++) {
		const struct scene_instance *in = &s->instances[i];
		uint32_t uses = 0;
		for (uint32_t j = 0; j < s->instance_count; j++)
			uses += s->instances[j].mesh == in->mesh;
		uint32_t n = s->meshes[in->mesh].triangle_count;
		flat[i] = in->anim.kind == SCENE_ANIM_NONE && (uses == 1 || n <= BVH_FLATTEN_SHARED_MAX);
		if (flat[i])
			world += n;
		else
			mesh_tree[in->mesh] = true;
	}
	return world;
}

/* The flattened instances' triangles at t = 0 (they do not move). */
static void
world_corners(const struct scene *s, const bool *flat, float (*out)[3], uint32_t *prim, uint32_t *inst)
{
	uint32_t k = 0, t = 0;
	for (uint32_t i = 0; i < s->instance_count; i++) {
		if (!flat[i])
			continue;
		float w[16];
		scene_instance_matrix(&s->instances[i], 0.0, w);
		const struct scene_mesh *m = &s->meshes[s->instances[i].mesh];
		for (uint32_t v = 0; v < 3u * m->triangle_count; v++, k++) {
			const float *p = &m->positions[m->indices[v] * 3u];
			for (int r = 0; r < 3; r++)
				out[k][r] = w[12 + r] + w[r] * p[0] + w[4 + r] * p[1] + w[8 + r] * p[2];
		}
		for (uint32_t j = 0; j < m->triangle_count; j++, t++) {
			prim[t] = j;
			inst[t] = i;
		}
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

static int
no_room(arena_temp tmp, uint64_t total)
{
	arena_temp_end(tmp);
	const uint64_t per_tri = sizeof(struct BvhTri) + sizeof(struct BvhNode) + 80; /* records, nodes, scratch */
	uint64_t bytes = total * per_tri;
	return err_fail(FAUST_EXIT_MEMORY,
			"compute tracer: no arena room for the BVH of %llu triangles (%llu bytes); raise --arena-mib",
			(unsigned long long)total, (unsigned long long)bytes);
}

int
bvh_build(struct bvh *b, arena *a, const struct scene *s)
{
	memset(b, 0, sizeof(*b));
	arena_temp tmp = arena_temp_begin(a);
	uint32_t mc = s->mesh_count ? s->mesh_count : 1, ic = s->instance_count ? s->instance_count : 1;
	b->mesh = arena_try_push(a, sizeof(struct bvh_mesh), mc, 16);
	b->flat = arena_try_push(a, sizeof(bool), ic, 16);
	bool *mesh_tree = arena_try_push(a, sizeof(bool), mc, 16);
	if (!b->mesh || !b->flat || !mesh_tree)
		return no_room(tmp, 0);
	uint64_t world = choose_flat(s, b->flat, mesh_tree);
	uint64_t total = world, cap = world > 1 ? world - 1 : 1, largest = world;
	for (uint32_t i = 0; i < s->mesh_count; i++) {
		uint32_t n = mesh_tree[i] ? s->meshes[i].triangle_count : 0;
		total += n;
		cap += n > 1 ? n - 1 : 1; /* inner nodes of a tree whose leaves hold >= 1 triangle */
		largest = n > largest ? n : largest;
	}
	/* the traversal stack keeps a leaf's count in a child index's top bits */
	if (total >= (1u << BVH_STACK_COUNT_SHIFT))
		return err_fail(FAUST_EXIT_INPUT, "scene has %llu triangles: the compute tracer's BVH takes under 2^29",
				(unsigned long long)total);
	size_t l = largest ? largest : 1;
	b->tris = arena_try_push(a, sizeof(struct BvhTri), total ? total : 1, 16);
	b->nodes = arena_try_push(a, sizeof(struct BvhNode), cap, 16);
	struct bvh_box *box = arena_try_push(a, sizeof(struct bvh_box), l, 16);
	float *cen = arena_try_push(a, 3 * sizeof(float), l, 16);
	uint32_t *ord = arena_try_push(a, sizeof(uint32_t), l, 16);
	struct task *stack = arena_try_push(a, sizeof(struct task), l, 16);
	size_t wl = world ? world : 1;
	float(*corners)[3] = arena_try_push(a, 3 * sizeof(float), 3u * wl, 16);
	uint32_t *wprim = arena_try_push(a, sizeof(uint32_t), wl, 16), *winst = arena_try_push(a, sizeof(uint32_t), wl, 16);
	if (!b->tris || !b->nodes || !box || !cen || !ord || !stack || !corners || !wprim || !winst)
		return no_room(tmp, total);
	uint32_t tri_base = 0;
	for (uint32_t i = 0; i < s->mesh_count; i++) {
		b->mesh[i].root = BVH_NO_TREE;
		if (!mesh_tree[i])
			continue;
		struct tri_source src = {s, (int32_t)i, NULL, NULL, NULL, s->meshes[i].triangle_count};
		build_source(&src, box, cen, ord, stack, b->nodes, b->node_count, b->tris, tri_base, &b->mesh[i]);
		b->node_count += b->mesh[i].node_count;
		b->depth = b->mesh[i].depth > b->depth ? b->mesh[i].depth : b->depth;
		tri_base += src.count;
	}
	b->world.root = BVH_NO_TREE;
	if (world) {
		world_corners(s, b->flat, corners, wprim, winst);
		struct tri_source src = {s, -1, corners, wprim, winst, (uint32_t)world};
		build_source(&src, box, cen, ord, stack, b->nodes, b->node_count, b->tris, tri_base, &b->world);
		b->node_count += b->world.node_count;
		b->depth = b->world.depth > b->depth ? b->world.depth : b->depth;
		tri_base += src.count;
	}
	b->tri_count = tri_base;
	/* keep the results, release the scratch and the nodes' unused tail */
	uint8_t *at = a->base + tmp.pos;
	at = slide_down(at, (void **)&b->mesh, sizeof(struct bvh_mesh) * mc);
	at = slide_down(at, (void **)&b->flat, sizeof(bool) * ic);
	at = slide_down(at, (void **)&b->tris, sizeof(struct BvhTri) * (b->tri_count ? b->tri_count : 1));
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
	bvh_box_empty(out);
	for (int c = 0; c < 8; c++) {
		float p[3] = {(c & 1) ? m->bounds_max[0] : m->bounds_min[0], (c & 2) ? m->bounds_max[1] : m->bounds_min[1],
			      (c & 4) ? m->bounds_max[2] : m->bounds_min[2]};
		struct bvh_box w;
		for (int r = 0; r < 3; r++) {
			w.lo[r] = model[12 + r] + model[r] * p[0] + model[4 + r] * p[1] + model[8 + r] * p[2];
			w.hi[r] = w.lo[r];
		}
		bvh_box_grow(out, &w);
	}
}

size_t
bvh_top_scratch(uint32_t n)
{
	/* bvh_top_build's three pushes, each padded to at most 16 bytes */
	return n ? (3u * sizeof(float) + sizeof(uint32_t) + sizeof(struct task)) * (size_t)n + 3 * 16 : 0;
}

void
bvh_top_build(struct BvhNode *out, const struct bvh_box *boxes, const uint32_t *roots, const uint32_t *ids, uint32_t n,
	      arena *scratch)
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
	struct builder bd = {boxes, cen, ord, out, 0, 1, BVH_TOP_SAH_DEPTH, roots, ids, 0, 0.0};
	build_tree(&bd, n, stack);
	arena_temp_end(tmp);
}

void
bvh_top_refit(struct BvhNode *nodes, uint32_t n, const struct bvh_box *boxes, const struct bvh_box *world)
{
	if (n == 0)
		return;
	/* children come after their parents: go backwards */
	for (uint32_t k = bvh_top_node_count(n); k-- > 0;)
		for (int side = 0; side < 2; side++) {
			uint32_t child = bvh_child(&nodes[k], side), count = bvh_child_count(&nodes[k], side);
			struct bvh_box b;
			if (count != 0) {
				b = child == BVH_ANY_INSTANCE ? *world : boxes[child];
			} else if (child != 0) {
				const struct BvhNode *c = &nodes[child];
				for (int a = 0; a < 3; a++) {
					b.lo[a] = fmin_(c->lo_l[a], c->lo_r[a]);
					b.hi[a] = fmax_(c->hi_l[a], c->hi_r[a]);
				}
			} else {
				continue; /* empty */
			}
			node_set(&nodes[k], side, &b, child, count);
		}
}
