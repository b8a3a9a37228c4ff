/* bvhaccel.h: the compute tracer's acceleration structure on the device.
 *
 * bvh.h's trees (built on the host in bvhaccel_plan, so their sizes are
 * exact in the memory plan) in two device-local buffers, uploaded once
 * through a staging buffer of the plan; and a top level per frame slot,
 * built by the CPU into a host-visible buffer and copied to its region at
 * the end of the node buffer (one buffer: the shader's node load needs no
 * choice of buffer): built once for a static scene, rebuilt or refit every
 * frame when something moves (--tlas, as accel.h's TLAS). The shader binds
 * B_BVH_NODES and B_BVH_TRIS (shaders/pt_compute.comp).
 * Loads: the shader reads the BVH and the scene's shading data (geom.h's
 * buffers: instances, materials, positions, normals, indices) as uniform
 * texel buffers (pt_compute.comp, B_BVH_* and B_TX_*), which llvmpipe
 * fetches a texel per lane at a time, where the device's
 * maxTexelBufferElements holds every view (Vulkan guarantees only 65536:
 * the showcase needs about a million) and it takes the rgb32 formats;
 * otherwise as storage buffers (pt_compute_storage.comp), the same values.
 * FAUST_MAX_TEXELS=N in the environment lowers the limit to N (tests).
 * Disabled (the pipeline tracer): 64-byte placeholders keep the descriptor
 * set valid; nothing is built.
 * Lifetime: bvhaccel_plan (before gpumem_allocate), bvhaccel_create
 * (after it), bvhaccel_upload once,
 * bvhaccel_record_top per frame.
 */
#ifndef FAUST_BVHACCEL_H
#define FAUST_BVHACCEL_H

#include "bvh.h"
#include "geom.h"
#include "gpumem.h"

struct bvhaccel {
	bool enabled;
	struct bvh bvh;
	double build_ms;          /* host build of every mesh tree, wall clock (clock.h) */
	uint32_t nodes, tris;     /* gpumem ids */
	const struct geom *geo;   /* the shading data the texel views show */
	bool texels;              /* loads through texel buffers; else storage buffers */
	/* the views the shader binds with texels (bvhaccel_create): B_BVH_NODES, B_BVH_TRIS, then B_TX_* */
	VkBufferView node_view, tri_view, position_view, normal_view, index_view;
	VkBufferView instance_view[FRAME_LAG], material_view[FRAME_LAG];
	uint32_t staging;         /* gpumem id; UINT32_MAX when disabled */
	uint32_t top[FRAME_LAG];  /* BvhNode[top_count], host-visible: copied into nodes */
	uint32_t top_count;       /* nodes of a top level */
	uint32_t top_depth;       /* its traversal stack bound */
	uint32_t leaves;          /* top-level leaves: the moving instances and the world tree */
	struct bvh_box *leaf_boxes; /* per leaf, world space, this frame */
	uint32_t *leaf_roots;     /* per leaf: its tree's root node */
	uint32_t *leaf_ids;       /* per leaf: the instance, or BVH_ANY_INSTANCE (world tree) */
	struct bvh_box *inst_boxes; /* per instance: leaf_boxes by instance (refit) */
	bool dynamic;             /* something moves: the top level follows every frame */
	bool refit;               /* refit a built top level instead of rebuilding it */
	bool top_built[FRAME_LAG];
};

/* enabled: the compute tracer; dynamic and update_mode as accel_plan's;
 * geo: the scene's planned geometry (its sizes choose the loads). */
int bvhaccel_plan(struct bvhaccel *b, struct gpumem *m, arena *a, const struct scene *s, const struct geom *geo,
		  bool enabled, bool dynamic, uint32_t update_mode);
/* The texel views, once memory is bound (nothing when disabled or with
 * storage-buffer loads); destroy takes a partial create. */
int bvhaccel_create(struct bvhaccel *b, struct gpu *g, struct gpumem *m);
void bvhaccel_destroy(struct bvhaccel *b, struct gpu *g);
/* Fills the staging buffer and records its copies (nothing when disabled). */
void bvhaccel_upload(struct bvhaccel *b, struct gpumem *m, VkCommandBuffer cmd);
/* Slot's top level for time t, built on the host and its copy into the
 * node buffer recorded into cmd, with barriers (a no-op when disabled, or
 * static and built). */
void bvhaccel_record_top(struct bvhaccel *b, struct gpumem *m, const struct scene *s, uint32_t slot, double t,
			 arena *scratch, VkCommandBuffer cmd);
/* The world tree's root when it is all there is (nothing moves: the
 * shader skips the top level, SC_WORLD_ROOT); else UINT32_MAX. */
uint32_t bvhaccel_world_root(const struct bvhaccel *b);
/* Where slot's top-level root sits in the node buffer (TracePush.top.x). */
uint32_t bvhaccel_top_root(const struct bvhaccel *b, uint32_t slot);

#endif
