/* test_bvh.c: src/bvh.c: the trees' structure (every triangle in one leaf,
 * boxes that contain what is below them, depth within the stated bound,
 * the layout the shader relies on), closest hits against brute force, the
 * top level and its refit. */
#include "bvh.h"
#include "meshgen.h"
#include "support.h"

#include <stdlib.h>
#include <string.h>

static uint32_t
rnd(uint32_t *s)
{
	*s = *s * 1664525u + 1013904223u;
	return *s >> 8;
}

static float
rndf(uint32_t *s)
{
	return (float)rnd(s) / 16777216.0f;
}

/* n random triangles of size about sz in the unit cube */
static void
soup(arena *a, struct scene_mesh *m, uint32_t n, float sz, uint32_t seed)
{
	memset(m, 0, sizeof(*m));
	m->vertex_count = 3 * n;
	m->triangle_count = n;
	m->positions = arena_push(a, float, 9u * n);
	m->normals = arena_push(a, float, 9u * n);
	m->indices = arena_push(a, uint32_t, 3u * n);
	for (uint32_t t = 0; t < n; t++) {
		float c[3] = {rndf(&seed), rndf(&seed), rndf(&seed)};
		for (uint32_t j = 0; j < 3; j++) {
			for (uint32_t k = 0; k < 3; k++)
				m->positions[(3 * t + j) * 3 + k] = c[k] + sz * (rndf(&seed) - 0.5f);
			m->indices[3 * t + j] = 3 * t + j;
		}
	}
	mesh_compute_bounds(m);
}

/* n copies of one triangle: no plane separates their centroids */
static void
stack_of(arena *a, struct scene_mesh *m, uint32_t n)
{
	soup(a, m, n, 0.1f, 7);
	for (uint32_t i = 9; i < 9u * n; i++)
		m->positions[i] = m->positions[i % 9];
	mesh_compute_bounds(m);
}

static bool
inside(const float *p, const float *lo, const float *hi)
{
	for (int k = 0; k < 3; k++)
		if (p[k] < lo[k] || p[k] > hi[k])
			return false;
	return true;
}

/* Walks mesh mi's tree: marks triangles, checks boxes, returns depth. */
static uint32_t
walk(const struct bvh *b, const struct scene_mesh *m, uint32_t tri_base, uint32_t node, uint8_t *seen,
     uint32_t *bad)
{
	const struct BvhNode *n = &b->nodes[node];
	uint32_t depth = 0;
	for (int side = 0; side < 2; side++) {
		const float *lo = side ? n->lo_r : n->lo_l, *hi = side ? n->hi_r : n->hi_l;
		uint32_t child = bvh_child(n, side), count = bvh_child_count(n, side);
		if (count == 0 && child == 0)
			continue; /* empty */
		if (count == 0) {
			if (side == 0 && child != node + 1)
				(*bad)++; /* left inner child right after its parent */
			const struct BvhNode *c = &b->nodes[child];
			if (!inside(c->lo_l, lo, hi) || !inside(c->hi_l, lo, hi))
				(*bad)++;
			uint32_t d = walk(b, m, tri_base, child, seen, bad);
			depth = d > depth ? d : depth;
			continue;
		}
		if (count > BVH_LEAF_MAX)
			(*bad)++;
		for (uint32_t i = child; i < child + count; i++) {
			const struct BvhTri *t = &b->tris[i];
			uint32_t prim;
			memcpy(&prim, &t->v0[3], 4);
			if (prim >= m->triangle_count || i < tri_base || seen[prim]++) {
				(*bad)++;
				continue;
			}
			const uint32_t *tri = &m->indices[3 * prim];
			for (int j = 0; j < 3; j++)
				if (!inside(&m->positions[tri[j] * 3], lo, hi))
					(*bad)++;
		}
	}
	return depth + 1;
}

static void
check_tree(const struct bvh *b, const struct scene_mesh *m, uint32_t mi, uint32_t tri_base, const char *what)
{
	uint8_t *seen = calloc(m->triangle_count + 1, 1);
	uint32_t bad = 0;
	uint32_t depth = walk(b, m, tri_base, b->mesh[mi].root, seen, &bad);
	uint32_t missing = 0;
	for (uint32_t t = 0; t < m->triangle_count; t++)
		missing += seen[t] != 1;
	CHECK(bad == 0, "%s: %u structural errors", what, bad);
	CHECK(missing == 0, "%s: %u of %u triangles not in exactly one leaf", what, missing, m->triangle_count);
	CHECK(depth <= b->mesh[mi].depth && b->mesh[mi].depth <= b->depth, "%s: depth %u, reported %u (max %u)",
	      what, depth, b->mesh[mi].depth, b->depth);
	uint32_t log2n = 0;
	while ((1u << log2n) < m->triangle_count)
		log2n++;
	CHECK(b->mesh[mi].depth <= BVH_SAH_DEPTH + log2n, "%s: depth %u over the bound %u", what,
	      b->mesh[mi].depth, BVH_SAH_DEPTH + log2n);
	free(seen);
}

/* One instance per mesh: moving (a spin), so each mesh gets a tree of its
 * own, or static at the identity, so they all go into the world tree. */
static struct scene *
scene_of(arena *a, struct scene_mesh *meshes, uint32_t n, bool moving)
{
	struct scene *s = arena_push(a, struct scene, 1);
	s->meshes = meshes;
	s->mesh_count = n;
	s->instances = arena_push(a, struct scene_instance, n);
	s->instance_count = n;
	for (uint32_t i = 0; i < n; i++) {
		struct scene_instance *in = &s->instances[i];
		in->mesh = i;
		for (int k = 0; k < 4; k++)
			in->transform[k * 5] = 1.0f;
		if (moving) {
			in->anim.kind = SCENE_ANIM_SPIN;
			in->anim.axis[1] = 1.0f;
			in->anim.speed = 1.0f;
		}
	}
	return s;
}

TEST(every_triangle_in_one_leaf_inside_its_boxes)
{
	arena *a = test_arena(64 << 20);
	struct scene_mesh *ms = arena_push(a, struct scene_mesh, 6);
	soup(a, &ms[0], 20000, 0.02f, 1);
	meshgen_sphere(a, &ms[1], 4);
	stack_of(a, &ms[2], 1000);
	soup(a, &ms[3], 1, 0.5f, 2);
	soup(a, &ms[4], 2, 0.5f, 3);
	soup(a, &ms[5], 5000, 0.9f, 4); /* big overlapping triangles */
	struct scene *s = scene_of(a, ms, 6, true);
	struct bvh b;
	CHECK(bvh_build(&b, a, s) == 0, "build failed");
	CHECK(b.world.root == BVH_NO_TREE, "moving instances in a world tree");
	static const char *const what[] = {"soup", "sphere", "stacked copies", "one triangle", "two triangles",
					   "overlapping"};
	uint32_t base = 0;
	for (uint32_t i = 0; i < 6; i++) {
		check_tree(&b, &ms[i], i, base, what[i]);
		base += ms[i].triangle_count;
	}
	CHECK(b.tri_count == base, "%u triangle records, %u triangles", b.tri_count, base);
	free(a->base);
	free(a);
}

/* ---- rays: the traversal the shader does, against every triangle ---- */
static bool
tri_hit(const struct BvhTri *t, const float *o, const float *d, float *tt)
{
	const float *e1 = t->e1, *e2 = t->e2;
	float pv[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
	float det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
	if (det == 0)
		return false;
	float inv = 1.0f / det, tv[3] = {o[0] - t->v0[0], o[1] - t->v0[1], o[2] - t->v0[2]};
	float u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) * inv;
	float qv[3] = {tv[1] * e1[2] - tv[2] * e1[1], tv[2] * e1[0] - tv[0] * e1[2], tv[0] * e1[1] - tv[1] * e1[0]};
	float v = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) * inv;
	float t_ = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) * inv;
	if (u < 0 || v < 0 || u + v > 1 || !(t_ > 0))
		return false;
	*tt = t_;
	return true;
}

static bool
box_hit(const float *lo, const float *hi, const float *o, const float *d, float tmax)
{
	float tn = 0, tf = tmax;
	for (int k = 0; k < 3; k++) {
		float inv = 1.0f / d[k], a = (lo[k] - o[k]) * inv, b = (hi[k] - o[k]) * inv;
		tn = fmaxf(tn, fminf(a, b));
		tf = fminf(tf, fmaxf(a, b));
	}
	return tn <= tf;
}

static float
traverse(const struct bvh *b, uint32_t root, const float *o, const float *d, uint32_t *tests)
{
	uint32_t stack[128], sp = 0, node = root;
	float best = INFINITY;
	for (;;) {
		const struct BvhNode *n = &b->nodes[node];
		uint32_t next[2], nn = 0;
		for (int side = 0; side < 2; side++) {
			const float *lo = side ? n->lo_r : n->lo_l, *hi = side ? n->hi_r : n->hi_l;
			if (!box_hit(lo, hi, o, d, best))
				continue;
			uint32_t child = bvh_child(n, side), count = bvh_child_count(n, side);
			if (count == 0) {
				next[nn++] = child;
				continue;
			}
			for (uint32_t i = child; i < child + count; i++) {
				float t;
				if (tri_hit(&b->tris[i], o, d, &t) && t < best)
					best = t;
			}
			*tests += count;
		}
		if (nn == 2)
			stack[sp++] = next[1];
		if (nn >= 1) {
			node = next[0];
		} else if (sp > 0) {
			node = stack[--sp];
		} else {
			break;
		}
	}
	return best;
}

TEST(closest_hits_match_brute_force)
{
	arena *a = test_arena(32 << 20);
	struct scene_mesh *ms = arena_push(a, struct scene_mesh, 1);
	soup(a, &ms[0], 3000, 0.1f, 11);
	struct bvh b;
	CHECK(bvh_build(&b, a, scene_of(a, ms, 1, true)) == 0, "build failed");
	uint32_t seed = 5, hits = 0, wrong = 0, tests = 0;
	for (int r = 0; r < 2000; r++) {
		float o[3] = {rndf(&seed), rndf(&seed), -1.0f};
		float d[3] = {0.2f * (rndf(&seed) - 0.5f), 0.2f * (rndf(&seed) - 0.5f), 1.0f};
		float brute = INFINITY;
		for (uint32_t i = 0; i < b.tri_count; i++) {
			float t;
			if (tri_hit(&b.tris[i], o, d, &t) && t < brute)
				brute = t;
		}
		float got = traverse(&b, b.mesh[0].root, o, d, &tests);
		hits += brute < INFINITY;
		wrong += got != brute;
	}
	CHECK(wrong == 0, "%u of 2000 rays: closest hit differs from brute force", wrong);
	CHECK(hits > 1000, "only %u rays hit: the test would prove little", hits);
	/* the tree must cull: a ray through the soup meets about 3000 * 0.1^2
	 * / 2 = 15 triangles' boxes; 2% of the triangles (60) is generous */
	CHECK(tests < 2000u * b.tri_count / 50u, "%.1f triangle tests a ray (of %u triangles)", tests / 2000.0,
	      b.tri_count);
	free(a->base);
	free(a);
}

TEST(top_level_one_leaf_per_instance_and_refit)
{
	arena *a = test_arena(8 << 20);
	for (uint32_t n = 1; n <= 600; n = n * 3 + 1) {
		struct bvh_box *bx = arena_push(a, struct bvh_box, n);
		uint32_t *roots = arena_push(a, uint32_t, n), *ids = arena_push(a, uint32_t, n);
		struct BvhNode *nodes = arena_push(a, struct BvhNode, bvh_top_node_count(n));
		uint32_t seed = n;
		for (uint32_t i = 0; i < n; i++) {
			for (int k = 0; k < 3; k++) {
				bx[i].lo[k] = rndf(&seed) * 10;
				bx[i].hi[k] = bx[i].lo[k] + rndf(&seed);
			}
			roots[i] = 1000 + 7 * i;
			ids[i] = i;
		}
		for (int pass = 0; pass < 2; pass++) {
			if (pass == 0) {
				bvh_top_build(nodes, bx, roots, ids, n, a);
			} else {
				for (uint32_t i = 0; i < n; i++)
					for (int k = 0; k < 3; k++) {
						bx[i].lo[k] += 3.0f * (float)i;
						bx[i].hi[k] += 3.0f * (float)i;
					}
				bvh_top_refit(nodes, n, bx, NULL);
			}
			uint32_t *seen = calloc(n, sizeof(uint32_t)), bad = 0, depth_max = 0;
			/* depth first over the nodes, tracking each node's level */
			uint32_t stack[256][2], sp = 0;
			stack[sp][0] = 0;
			stack[sp++][1] = 1;
			while (sp > 0) {
				sp--;
				uint32_t k = stack[sp][0], lvl = stack[sp][1];
				depth_max = lvl > depth_max ? lvl : depth_max;
				for (int side = 0; side < 2; side++) {
					const struct BvhNode *nd = &nodes[k];
					const float *lo = side ? nd->lo_r : nd->lo_l, *hi = side ? nd->hi_r : nd->hi_l;
					uint32_t child = bvh_child(nd, side), count = bvh_child_count(nd, side);
					if (count == 0 && child == 0)
						continue;
					if (count == 0) {
						stack[sp][0] = child;
						stack[sp++][1] = lvl + 1;
						continue;
					}
					if (child >= n || count != roots[child] + 1 || seen[child]++)
						bad++;
					else if (!inside(bx[child].lo, lo, hi) || !inside(bx[child].hi, lo, hi))
						bad++;
				}
			}
			for (uint32_t i = 0; i < n; i++)
				bad += seen[i] != 1;
			CHECK(bad == 0, "%u instances, pass %d: %u errors", n, pass, bad);
			CHECK(depth_max <= bvh_top_depth(n), "%u instances: depth %u over the bound %u", n, depth_max,
			      bvh_top_depth(n));
			free(seen);
		}
	}
	free(a->base);
	free(a);
}

/* Static instances: one world-space tree whose triangles name their
 * instance and mesh triangle, at the instances' transforms. */
TEST(static_instances_share_one_world_tree)
{
	arena *a = test_arena(16 << 20);
	struct scene_mesh *ms = arena_push(a, struct scene_mesh, 2);
	soup(a, &ms[0], 500, 0.1f, 21);
	meshgen_sphere(a, &ms[1], 2);
	struct scene *s = scene_of(a, ms, 2, false);
	s->instances[1].transform[12] = 1e4f; /* translated: world coordinates, not object ones */
	struct bvh b;
	CHECK(bvh_build(&b, a, s) == 0, "build failed");
	CHECK(b.world.root != BVH_NO_TREE && b.flat[0] && b.flat[1], "static instances not flattened");
	CHECK(b.mesh[0].root == BVH_NO_TREE && b.mesh[1].root == BVH_NO_TREE, "a mesh tree nobody traverses");
	CHECK(b.tri_count == 500 + 320, "%u triangle records", b.tri_count);
	uint32_t bad = 0, seen[2] = {0, 0};
	for (uint32_t i = 0; i < b.tri_count; i++) {
		uint32_t prim, inst;
		memcpy(&prim, &b.tris[i].v0[3], 4);
		memcpy(&inst, &b.tris[i].e1[3], 4);
		if (inst > 1 || prim >= ms[inst].triangle_count) {
			bad++;
			continue;
		}
		seen[inst]++;
		const float *p0 = &ms[inst].positions[ms[inst].indices[3 * prim] * 3];
		float dx = inst ? 1e4f : 0.0f;
		if (b.tris[i].v0[0] != p0[0] + dx || b.tris[i].v0[1] != p0[1] || b.tris[i].v0[2] != p0[2])
			bad++;
	}
	CHECK(bad == 0 && seen[0] == 500 && seen[1] == 320, "%u wrong records; %u and %u per instance", bad, seen[0],
	      seen[1]);
	free(a->base);
	free(a);
}

int
main(void)
{
	RUN(every_triangle_in_one_leaf_inside_its_boxes);
	RUN(closest_hits_match_brute_force);
	RUN(top_level_one_leaf_per_instance_and_refit);
	RUN(static_instances_share_one_world_tree);
	return test_summary("test_bvh");
}
