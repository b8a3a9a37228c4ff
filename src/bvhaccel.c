/* bvhaccel.c: faust's BVH in the memory plan, its upload and the top level
 * per frame (see bvhaccel.h). */
#include "bvhaccel.h"

#include "accel.h"
#include "clock.h"
#include "err.h"
#include "vkutil.h"

#include <string.h>

int
bvhaccel_plan(struct bvhaccel *b, struct gpumem *m, arena *a, const struct scene *s, bool enabled, bool dynamic,
	      uint32_t update_mode)
{
	memset(b, 0, sizeof(*b));
	b->enabled = enabled;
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
	/* the shader fetches both as texel buffers (uvec4 texels): lavapipe
	 * gathers a texel in one load a lane, a storage buffer a word at a time */
	uint64_t max_texels = m->g->props.limits.maxTexelBufferElements;
	uint64_t texels = (nbytes + FRAME_LAG * topbytes) / 16u > tbytes / 16u ? (nbytes + FRAME_LAG * topbytes) / 16u
									     : tbytes / 16u;
	if (texels > max_texels)
		return err_fail(FAUST_EXIT_NO_DEVICE,
				"compute tracer: the BVH needs %llu texels in one texel buffer; the device takes %llu "
				"(maxTexelBufferElements)",
				(unsigned long long)texels, (unsigned long long)max_texels);
	const VkBufferUsageFlags tx = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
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
view_create(struct gpu *g, struct gpumem *m, uint32_t res, VkBufferView *out)
{
	VkBufferViewCreateInfo ci = {VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
	ci.buffer = gpumem_get(m, res)->buffer;
	ci.format = VK_FORMAT_R32G32B32A32_UINT;
	ci.range = VK_WHOLE_SIZE;
	VK_CHECK(vkCreateBufferView(g->device, &ci, &g->alloc, out));
	return 0;
}

int
bvhaccel_create(struct bvhaccel *b, struct gpu *g, struct gpumem *m)
{
	if (!b->enabled)
		return 0;
	TRY(view_create(g, m, b->nodes, &b->node_view));
	return view_create(g, m, b->tris, &b->tri_view);
}

void
bvhaccel_destroy(struct bvhaccel *b, struct gpu *g)
{
	vkDestroyBufferView(g->device, b->tri_view, &g->alloc);
	vkDestroyBufferView(g->device, b->node_view, &g->alloc);
	b->tri_view = b->node_view = VK_NULL_HANDLE;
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
