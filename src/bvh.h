/* bvh.h: faust's own bounding volume hierarchy, built on the host (the
 * compute tracer's; the pipeline tracer uses the driver's, accel.h).
 *
 * Binary trees with binned SAH splits (Wald 2007: BVH_BINS bins on each
 * axis, leaf or split by the SAH cost), laid out for shaders/pt_compute.comp:
 * an inner node holds both children's boxes (one load tests two), nodes are
 * depth first with the left child right after its parent, and a leaf's
 * triangles are consecutive BvhTri records (v0 and two edges, for the
 * Moeller-Trumbore test) in leaf order. Below depth BVH_SAH_DEPTH splits are
 * object medians, so a tree is never deeper than BVH_SAH_DEPTH + log2(n):
 * the shader's traversal stack is sized from bvh.depth.
 *
 * Bottom level, built once at load (bvh_build): the static world tree over
 * every instance that never moves, its triangles in world space (one level
 * of traversal and no transform for them: the built-in box is all static),
 * and one tree per mesh that a moving instance uses, in object space. Top
 * level: a leaf per moving instance (its world box now) and one for the
 * world tree, rebuilt or refit whenever something moves (bvh_top_build,
 * bvh_top_refit); its size and depth bound depend only on its leaf count.
 * Memory: bvh_build keeps the trees and triangles in the arena it is given
 * (scratch is released; the results slide down over it, so pointers taken
 * into that arena during the call are stale afterwards). Does not: touch
 * Vulkan (bvhaccel.h puts these on the device).
 */
#ifndef FAUST_BVH_H
#define FAUST_BVH_H

#include "scene.h"
#include "shared.h"

#define BVH_BINS 16        /* SAH candidate planes per axis: 15; more bought nothing on the armadillo */
#define BVH_LEAF_MAX 4     /* triangles a leaf holds at most (< 8: the traversal stack's count bits) */
#define BVH_COST_NODE 1.0f /* SAH: visiting a node (two box tests), in triangle tests */
#define BVH_SAH_DEPTH 40   /* deeper nodes split at the object median: bounds the depth */
#define BVH_TOP_SAH_DEPTH 8 /* the same for the top level, rebuilt every frame */
#define BVH_FLATTEN_SHARED_MAX 4096 /* a static mesh instanced more than once goes into the world tree up to this size */
#define BVH_NO_TREE UINT32_MAX      /* bvh_mesh.root of a mesh no instance traverses */
#define BVH_ANY_INSTANCE UINT32_MAX /* BvhTri e1.w of a mesh tree: the instance being traversed; top leaf: the world tree */

_Static_assert(BVH_LEAF_MAX < (1u << (32u - BVH_STACK_COUNT_SHIFT)), "a leaf's count fits a stack entry's top bits");

struct bvh_box {
	float lo[3], hi[3];
};

/* Boxes for the SAH builds (this one and mesh_order's triangle order):
 * empty (lo +inf, hi -inf), grown by another box, half the surface area
 * (SAH costs only compare). Inputs are finite. */
void bvh_box_empty(struct bvh_box *b);
void bvh_box_grow(struct bvh_box *b, const struct bvh_box *x);
float bvh_box_area(const struct bvh_box *b);

struct bvh_mesh {
	uint32_t root;       /* its root in bvh.nodes; BVH_NO_TREE: none built */
	uint32_t node_count;
	uint32_t depth;      /* inner-node levels (the traversal stack it needs) */
	float sah;           /* SAH cost of the tree, relative to its root box (triangle tests per ray) */
	struct bvh_box box;  /* the root's */
};

struct bvh {
	struct BvhNode *nodes; /* every mesh's tree; leaves index tris */
	uint32_t node_count;
	struct BvhTri *tris;   /* every mesh's triangles in leaf order (w: mesh-local index) */
	uint32_t tri_count;
	struct bvh_mesh *mesh; /* per scene mesh: the mesh trees */
	struct bvh_mesh world; /* the static world tree (root BVH_NO_TREE: no static instance) */
	bool *flat;            /* per instance: in the world tree */
	uint32_t depth;        /* deepest tree */
};

/* Every mesh's tree. 0, or FAUST_EXIT_MEMORY (raise --arena-mib) or
 * FAUST_EXIT_INPUT (2^29 triangles or more) after a message. */
int bvh_build(struct bvh *b, arena *a, const struct scene *s);

/* Top level over n leaves: the nodes it needs and the inner-node levels it
 * can reach, whatever the leaves' boxes. */
uint32_t bvh_top_node_count(uint32_t n);
uint32_t bvh_top_depth(uint32_t n);
/* World box of mesh m under the column-major object-to-world matrix. */
void bvh_instance_box(const struct scene_mesh *m, const float model[16], struct bvh_box *out);
/* Builds the top level over n leaves into out[bvh_top_node_count(n)]: leaf
 * i has box boxes[i], child ids[i] (an instance, or BVH_ANY_INSTANCE for the
 * world tree) and count roots[i] + 1 (its tree's root node + 1).
 * scratch: temporary memory, released before returning. */
/* The scratch bytes bvh_top_build of n leaves pushes (the frame arena's need). */
size_t bvh_top_scratch(uint32_t n);
void bvh_top_build(struct BvhNode *out, const struct bvh_box *boxes, const uint32_t *roots, const uint32_t *ids,
		   uint32_t n, arena *scratch);
/* New boxes, the same tree: every node's boxes from its leaves up; a leaf's
 * from boxes[instance], or world for the world tree. */
void bvh_top_refit(struct BvhNode *nodes, uint32_t n, const struct bvh_box *boxes, const struct bvh_box *world);

/* A node child's fields (shared.h's BvhNode): side 0 left, 1 right. */
uint32_t bvh_child(const struct BvhNode *node, int side);
uint32_t bvh_child_count(const struct BvhNode *node, int side);

#endif
