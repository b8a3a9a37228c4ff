/* bvhaccel.c: faust's BVH in the memory plan, its upload and the top level
 * per frame (see bvhaccel.h). */
#include "bvhaccel.h"

#include "accel.h"
#include "clock.h"
#include "err.h"
#include "vkutil.h"

#include <stdlib.h>
#include <string.h>

/* The texel formats the views use beyond rgba32ui (mandatory): positions
 * and normals rgb32f, indices rgb32ui. */
static bool
rgb32_texels(const struct gpu *g)
{
	static const VkFormat fmts[] = {VK_FORMAT_R32G32B32_SFLOAT, VK_FORMAT_R32G32B32_UINT};
	for (size_t i = 0; i < ARRAY_SIZE(fmts); i++) {
		VkFormatProperties fp;
		vkGetPhysicalDeviceFormatProperties(g->phys, fmts[i], &fp);
		if (!(fp.bufferFeatures & VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT))
			return false;
	}
	return true;
}

/* Texel buffers or storage buffers: every view within the device's limit
 * (the BVH node view holds the trees and the top levels). */
static void
loads_choose(struct bvhaccel *b, const struct gpu *g, const struct scene *s, VkDeviceSize node_bytes,
	     VkDeviceSize tri_bytes)
{
	const uint64_t views[] = {
		node_bytes / 16u,
		tri_bytes / 16u,
		b->geo->vertex_count, /* positions, normals: a vertex a texel */
		b->geo->index_count / 3u,
		(uint64_t)s->instance_count * (sizeof(struct InstanceData) / 16u),
		(uint64_t)s->material_count * (sizeof(struct MaterialData) / 16u),
	};
	uint64_t needed = 0;
	for (size_t i = 0; i < ARRAY_SIZE(views); i++)
		if (views[i] > needed)
			needed = views[i];
	uint64_t max = g->props.limits.maxTexelBufferElements;
	const char *env = getenv("FAUST_MAX_TEXELS");
	if (env && *env) {
		char *end;
		unsigned long long v = strtoull(env, &end, 10);
		if (*end == '\0' && v < max)
			max = v;
	}
	b->texels = needed <= max && rgb32_texels(g);
}

int
bvhaccel_plan(struct bvhaccel *b, struct gpumem *m, arena *a, const struct scene *s, const struct geom *geo,
	      bool enabled, bool dynamic, uint32_t update_mode)
{
	memset(b, 0, sizeof(*b));
	b->enabled = enabled;
	b->geo = geo;
	b->staging = UINT32_MAX;
	const VkBufferUsageFlags use = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
	const VkMemoryPropertyFlags dl = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
	const VkMemoryPropertyFlags hv = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
	if (!enabled) {
		TRY(gpumem_buffer(m, "BVH nodes (unused)", GPUMEM_PASS_ACCEL, sizeof(struct BvhNode), use, 0, dl,
				  &b->nodes));
		TRY(gpumem_buffer(m, "BVH triangles (unused)", GPUMEM_PASS_ACCEL, sizeof(struct BvhTri), use, 0, dl,
				  &b->tris));
		return 0;
	}
	double t0 = clock_now_s();
	TRY(bvh_build(&b->bvh, a, s));
	b->build_ms = (clock_now_s() - t0) * 1e3;
	b->dynamic = dynamic;
	if (update_mode == ACCEL_TLAS_AUTO)
		update_mode = s->instance_count <= ACCEL_REBUILD_MAX ? ACCEL_TLAS_REBUILD : ACCEL_TLAS_REFIT;
	b->refit = update_mode == ACCEL_TLAS_REFIT;
	/* top-level leaves: each moving (not flattened) instance, then the world tree */
	uint32_t n = s->instance_count ? s->instance_count : 1;
	b->leaf_boxes = arena_push(a, struct bvh_box, n + 1);
	b->leaf_roots = arena_push(a, uint32_t, n + 1);
	b->leaf_ids = arena_push(a, uint32_t, n + 1);
	b->inst_boxes = arena_push(a, struct bvh_box, n);
	for (uint32_t i = 0; i < s->instance_count; i++)
		if (!b->bvh.flat[i]) {
			b->leaf_roots[b->leaves] = b->bvh.mesh[s->instances[i].mesh].root;
			b->leaf_ids[b->leaves++] = i;
		}
	if (b->bvh.world.root != BVH_NO_TREE) {
		b->leaf_roots[b->leaves] = b->bvh.world.root;
		b->leaf_ids[b->leaves] = BVH_ANY_INSTANCE;
		b->leaf_boxes[b->leaves++] = b->bvh.world.box;
	}
	b->top_count = bvh_top_node_count(b->leaves);
	b->top_depth = bvh_top_depth(b->leaves);
	/* one node buffer: the trees, then each slot's top level (copied in per frame) */
	VkDeviceSize nbytes = (VkDeviceSize)b->bvh.node_count * sizeof(struct BvhNode);
	VkDeviceSize tbytes = (VkDeviceSize)(b->bvh.tri_count ? b->bvh.tri_count : 1) * sizeof(struct BvhTri);
	VkDeviceSize topbytes = (VkDeviceSize)b->top_count * sizeof(struct BvhNode);
	/* texel buffers (uvec4 texels) where every view fits: lavapipe gathers
	 * a texel in one load a lane, a storage buffer a word at a time */
	loads_choose(b, m->g, s, nbytes + FRAME_LAG * topbytes, tbytes);
	const VkBufferUsageFlags tx = (b->texels ? VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT : use) |
				      VK_BUFFER_USAGE_TRANSFER_DST_BIT;
	TRY(gpumem_buffer(m, "BVH nodes", GPUMEM_PASS_ACCEL, nbytes + FRAME_LAG * topbytes, tx, 0, dl, &b->nodes));
	TRY(gpumem_buffer(m, "BVH triangles", GPUMEM_PASS_ACCEL, tbytes, tx, 0, dl, &b->tris));
	TRY(gpumem_buffer(m, "BVH staging", GPUMEM_PASS_UNIFORM, nbytes + tbytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, hv,
			  0, &b->staging));
	/* read by the upload's copies only: frame resources take its memory after */
	gpumem_use(m, b->staging, GPUMEM_AT_UPLOAD, GPUMEM_AT_UPLOAD, false);
	for (uint32_t f = 0; f < FRAME_LAG; f++) {
		char name[GPUMEM_NAME_MAX];
		snprintf(name, sizeof(name), "BVH top level [%u]", f);
		TRY(gpumem_buffer(m, name, GPUMEM_PASS_ACCEL, topbytes,
				  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT, hv, 0, &b->top[f]));
	}
	return 0;
}

static int
view_create(struct gpu *g, struct gpumem *m, uint32_t res, VkFormat format, VkBufferView *out)
{
	VkBufferViewCreateInfo ci = {VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
	ci.buffer = gpumem_get(m, res)->buffer;
	ci.format = format;
	ci.range = VK_WHOLE_SIZE;
	VK_CHECK(vkCreateBufferView(g->device, &ci, &g->alloc, out));
	return 0;
}

int
bvhaccel_create(struct bvhaccel *b, struct gpu *g, struct gpumem *m)
{
	if (!b->enabled || !b->texels)
		return 0;
	const VkFormat u4 = VK_FORMAT_R32G32B32A32_UINT;
	TRY(view_create(g, m, b->nodes, u4, &b->node_view));
	TRY(view_create(g, m, b->tris, u4, &b->tri_view));
	TRY(view_create(g, m, b->geo->positions, VK_FORMAT_R32G32B32_SFLOAT, &b->position_view));
	TRY(view_create(g, m, b->geo->normals, VK_FORMAT_R32G32B32_SFLOAT, &b->normal_view));
	TRY(view_create(g, m, b->geo->indices, VK_FORMAT_R32G32B32_UINT, &b->index_view));
	for (uint32_t f = 0; f < FRAME_LAG; f++) {
		TRY(view_create(g, m, b->geo->instances[f], u4, &b->instance_view[f]));
		TRY(view_create(g, m, b->geo->materials[f], u4, &b->material_view[f]));
	}
	return 0;
}

void
bvhaccel_destroy(struct bvhaccel *b, struct gpu *g)
{
	for (uint32_t f = FRAME_LAG; f-- > 0;) {
		vkDestroyBufferView(g->device, b->material_view[f], &g->alloc);
		vkDestroyBufferView(g->device, b->instance_view[f], &g->alloc);
		b->material_view[f] = b->instance_view[f] = VK_NULL_HANDLE;
	}
	vkDestroyBufferView(g->device, b->index_view, &g->alloc);
	vkDestroyBufferView(g->device, b->normal_view, &g->alloc);
	vkDestroyBufferView(g->device, b->position_view, &g->alloc);
	vkDestroyBufferView(g->device, b->tri_view, &g->alloc);
	vkDestroyBufferView(g->device, b->node_view, &g->alloc);
	b->index_view = b->normal_view = b->position_view = b->tri_view = b->node_view = VK_NULL_HANDLE;
}

void
bvhaccel_upload(struct bvhaccel *b, struct gpumem *m, VkCommandBuffer cmd)
{
	if (!b->enabled)
		return;
	struct gpumem_res *st = gpumem_get(m, b->staging);
	VkDeviceSize nbytes = (VkDeviceSize)b->bvh.node_count * sizeof(struct BvhNode);
	VkDeviceSize tbytes = (VkDeviceSize)b->bvh.tri_count * sizeof(struct BvhTri);
	memcpy(st->map, b->bvh.nodes, nbytes);
	if (tbytes)
		memcpy((uint8_t *)st->map + nbytes, b->bvh.tris, tbytes);
	VkBufferCopy c = {0, 0, nbytes};
	vkCmdCopyBuffer(cmd, st->buffer, gpumem_get(m, b->nodes)->buffer, 1, &c);
	if (tbytes) {
		c = (VkBufferCopy){nbytes, 0, tbytes};
		vkCmdCopyBuffer(cmd, st->buffer, gpumem_get(m, b->tris)->buffer, 1, &c);
	}
	vkutil_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
		       VK_ACCESS_SHADER_READ_BIT);
}

uint32_t
bvhaccel_world_root(const struct bvhaccel *b)
{
	bool alone = b->enabled && b->leaves == 1 && b->leaf_ids[0] == BVH_ANY_INSTANCE;
	return alone ? b->bvh.world.root : UINT32_MAX;
}

uint32_t
bvhaccel_top_root(const struct bvhaccel *b, uint32_t slot)
{
	return b->bvh.node_count + slot * b->top_count;
}

void
bvhaccel_record_top(struct bvhaccel *b, struct gpumem *m, const struct scene *s, uint32_t slot, double t,
		    arena *scratch, VkCommandBuffer cmd)
{
	if (!b->enabled || (b->top_built[slot] && !b->dynamic))
		return;
	for (uint32_t k = 0; k < b->leaves; k++) {
		uint32_t i = b->leaf_ids[k];
		if (i == BVH_ANY_INSTANCE)
			continue; /* the world tree's box does not change */
		float w[16];
		scene_instance_matrix(&s->instances[i], t, w);
		bvh_instance_box(&s->meshes[s->instances[i].mesh], w, &b->leaf_boxes[k]);
		b->inst_boxes[i] = b->leaf_boxes[k];
	}
	struct gpumem_res *top = gpumem_get(m, b->top[slot]);
	if (b->top_built[slot] && b->refit)
		bvh_top_refit(top->map, b->leaves, b->inst_boxes, &b->bvh.world.box);
	else
		bvh_top_build(top->map, b->leaf_boxes, b->leaf_roots, b->leaf_ids, b->leaves, scratch);
	b->top_built[slot] = true;
	/* this slot's region: the frame FRAME_LAG back may still read it */
	vkutil_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
		       VK_ACCESS_TRANSFER_WRITE_BIT);
	VkBufferCopy c = {0, (VkDeviceSize)bvhaccel_top_root(b, slot) * sizeof(struct BvhNode),
			  (VkDeviceSize)b->top_count * sizeof(struct BvhNode)};
	vkCmdCopyBuffer(cmd, top->buffer, gpumem_get(m, b->nodes)->buffer, 1, &c);
	vkutil_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
		       VK_ACCESS_SHADER_READ_BIT);
}
