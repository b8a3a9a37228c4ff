/* vkutil.h: the Vulkan boilerplate every pass shares.
 *
 * Barriers, descriptor set layouts, pools and writes described by one table
 * of binding types (binding i has types[i]), pipeline layouts with one push
 * constant range, shader modules from the baked-in table, compute pipelines,
 * copies between images and buffers, and a compute dispatch over an image.
 * Every image is in VK_IMAGE_LAYOUT_GENERAL outside a render pass (faust
 * binds them as storage images everywhere): the writes and copies here use it.
 * Does not: own any object (the caller keeps and destroys what it creates),
 * know about passes or the memory plan beyond gpumem ids in
 * vkutil_set_write_res.
 * Lifetime: none; every function works on the caller's objects.
 */
#ifndef FAUST_VKUTIL_H
#define FAUST_VKUTIL_H

#include "gpumem.h"

#define VKUTIL_BINDINGS_MAX 40 /* bindings of one set (shared.h's B_COUNT is the largest) */

/* >>barriers */
/* One global memory barrier: src stages' src_access before dst stages' dst_access. */
void vkutil_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access,
		    VkPipelineStageFlags dst, VkAccessFlags dst_access);
/* A layout transition of a colour image's one mip and layer. */
void vkutil_image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
			  VkPipelineStageFlags src, VkAccessFlags src_access, VkPipelineStageFlags dst,
			  VkAccessFlags dst_access);
/* All of one buffer, src_access before dst_access. */
void vkutil_buffer_barrier(VkCommandBuffer cmd, VkBuffer buffer, VkPipelineStageFlags src, VkAccessFlags src_access,
			   VkPipelineStageFlags dst, VkAccessFlags dst_access);

/* >>descriptors: binding i of a set has types[i], count bindings, one descriptor each */
int vkutil_set_layout_create(struct gpu *g, const VkDescriptorType *types, uint32_t count, VkShaderStageFlags stages,
			     VkDescriptorSetLayout *out);
/* One set layout and push_size bytes of push constants (0: none) for push_stages. */
int vkutil_pipeline_layout_create(struct gpu *g, VkDescriptorSetLayout set, uint32_t push_size,
				  VkShaderStageFlags push_stages, VkPipelineLayout *out);
/* A pool for sets sets of the layout types describes. */
int vkutil_pool_create(struct gpu *g, const VkDescriptorType *types, uint32_t count, uint32_t sets,
		       VkDescriptorPool *out);
/* n sets of layout from pool. */
int vkutil_sets_allocate(struct gpu *g, VkDescriptorPool pool, VkDescriptorSetLayout layout, uint32_t n,
			 VkDescriptorSet *out);

/* Destroys what the three calls above made, in their mirror order, each one
 * only if set, and zeroes the handles (sets go with their pool). */
void vkutil_layouts_destroy(struct gpu *g, VkDescriptorPool *pool, VkPipelineLayout *layout,
			    VkDescriptorSetLayout *set_layout);

/* What binding i points at, by its type: the TLAS, a buffer (whole), an
 * image view (GENERAL) or a texel buffer view. */
struct vkutil_desc {
	VkAccelerationStructureKHR tlas;
	VkBuffer buffer;
	VkImageView view;
	VkBufferView texel;
};
/* Writes every binding of set from d[i]. */
void vkutil_set_write(struct gpu *g, VkDescriptorSet set, const VkDescriptorType *types, uint32_t count,
		      const struct vkutil_desc *d);
/* The same from the memory plan: res[i] is binding i's buffer or image id;
 * tlas for a TLAS binding; texel[i] for a texel buffer binding (texel may
 * be NULL where there is none). */
void vkutil_set_write_res(struct gpu *g, struct gpumem *m, VkDescriptorSet set, const VkDescriptorType *types,
			  uint32_t count, const uint32_t *res, VkAccelerationStructureKHR tlas, const VkBufferView *texel);

/* >>pipelines */
/* Shader module from the baked-in table; fails if name is unknown. */
int vkutil_shader_module(struct gpu *g, const char *name, VkShaderModule *out);
/* A compute pipeline of a baked-in shader ("resolve_comp") with layout; spec: specialization constants, or NULL. */
int vkutil_compute_pipeline(struct gpu *g, const char *name, VkPipelineLayout layout,
			    const VkSpecializationInfo *spec, VkPipeline *out);

/* Destroys *p if set and zeroes it. */
void vkutil_pipeline_destroy(struct gpu *g, VkPipeline *p);

/* >>commands */
/* Binds pipe and set 0, pushes size bytes of push, and covers width x height with PT_WORKGROUP tiles. */
void vkutil_dispatch(VkCommandBuffer cmd, VkPipeline pipe, VkPipelineLayout layout, VkDescriptorSet set,
		     const void *push, uint32_t size, uint32_t width, uint32_t height);
/* A whole width x height colour image (GENERAL) to another of the same format. */
void vkutil_copy_image(VkCommandBuffer cmd, VkImage src, VkImage dst, uint32_t width, uint32_t height);
/* A whole width x height colour image (GENERAL) to a tightly packed buffer, and back. */
void vkutil_copy_image_to_buffer(VkCommandBuffer cmd, VkImage image, VkBuffer buffer, uint32_t width,
				 uint32_t height);
void vkutil_copy_buffer_to_image(VkCommandBuffer cmd, VkBuffer buffer, VkImage image, VkImageLayout layout,
				 uint32_t width, uint32_t height);

#endif
