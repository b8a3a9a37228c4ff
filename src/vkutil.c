/* vkutil.c: the Vulkan boilerplate every pass shares (see vkutil.h). */
#include "vkutil.h"

#include "err.h"
#include "shaders.h"
#include "shared.h"

#define COLOR_RANGE ((VkImageSubresourceRange){VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1})
#define COLOR_LAYERS ((VkImageSubresourceLayers){VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1})
#define SETS_PER_CALL 32 /* vkutil_sets_allocate: layouts on the stack, in chunks */

/* >>barriers */
void
vkutil_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access, VkPipelineStageFlags dst,
	       VkAccessFlags dst_access)
{
	VkMemoryBarrier mb = {VK_STRUCTURE_TYPE_MEMORY_BARRIER};
	mb.srcAccessMask = src_access;
	mb.dstAccessMask = dst_access;
	vkCmdPipelineBarrier(cmd, src, dst, 0, 1, &mb, 0, NULL, 0, NULL);
}

void
vkutil_image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
		     VkPipelineStageFlags src, VkAccessFlags src_access, VkPipelineStageFlags dst,
		     VkAccessFlags dst_access)
{
	const VkImageMemoryBarrier b = {.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER,
					.srcAccessMask = src_access, .dstAccessMask = dst_access,
					.oldLayout = from, .newLayout = to,
					.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
					.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
					.image = image, .subresourceRange = COLOR_RANGE};
	vkCmdPipelineBarrier(cmd, src, dst, 0, 0, NULL, 0, NULL, 1, &b);
}

void
vkutil_buffer_barrier(VkCommandBuffer cmd, VkBuffer buffer, VkPipelineStageFlags src, VkAccessFlags src_access,
		      VkPipelineStageFlags dst, VkAccessFlags dst_access)
{
	const VkBufferMemoryBarrier b = {.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER,
					 .srcAccessMask = src_access, .dstAccessMask = dst_access,
					 .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
					 .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
					 .buffer = buffer, .offset = 0, .size = VK_WHOLE_SIZE};
	vkCmdPipelineBarrier(cmd, src, dst, 0, 0, NULL, 1, &b, 0, NULL);
}

/* >>descriptors */
int
vkutil_set_layout_create(struct gpu *g, const VkDescriptorType *types, uint32_t count, VkShaderStageFlags stages,
			 VkDescriptorSetLayout *out)
{
	VkDescriptorSetLayoutBinding b[VKUTIL_BINDINGS_MAX];
	if (count > VKUTIL_BINDINGS_MAX)
		return err_fail(FAUST_EXIT_VULKAN, "a set of %u bindings: at most %u", count, VKUTIL_BINDINGS_MAX);
	for (uint32_t i = 0; i < count; i++)
		b[i] = (VkDescriptorSetLayoutBinding){i, types[i], 1, stages, NULL};
	VkDescriptorSetLayoutCreateInfo ci = {VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
	ci.bindingCount = count;
	ci.pBindings = b;
	VK_CHECK(vkCreateDescriptorSetLayout(g->device, &ci, &g->alloc, out));
	return 0;
}

int
vkutil_pipeline_layout_create(struct gpu *g, VkDescriptorSetLayout set, uint32_t push_size,
			      VkShaderStageFlags push_stages, VkPipelineLayout *out)
{
	VkPushConstantRange pc = {push_stages, 0, push_size};
	VkPipelineLayoutCreateInfo ci = {VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
	ci.setLayoutCount = 1;
	ci.pSetLayouts = &set;
	ci.pushConstantRangeCount = push_size > 0;
	ci.pPushConstantRanges = push_size > 0 ? &pc : NULL;
	VK_CHECK(vkCreatePipelineLayout(g->device, &ci, &g->alloc, out));
	return 0;
}

int
vkutil_pool_create(struct gpu *g, const VkDescriptorType *types, uint32_t count, uint32_t sets,
		   VkDescriptorPool *out)
{
	/* one size per distinct type, in the order the table first names it */
	VkDescriptorPoolSize sizes[VKUTIL_BINDINGS_MAX];
	uint32_t n = 0;
	for (uint32_t i = 0; i < count && i < VKUTIL_BINDINGS_MAX; i++) {
		uint32_t k = 0;
		while (k < n && sizes[k].type != types[i])
			k++;
		if (k == n)
			sizes[n++] = (VkDescriptorPoolSize){types[i], 0};
		sizes[k].descriptorCount += sets;
	}
	VkDescriptorPoolCreateInfo ci = {VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
	ci.maxSets = sets;
	ci.poolSizeCount = n;
	ci.pPoolSizes = sizes;
	VK_CHECK(vkCreateDescriptorPool(g->device, &ci, &g->alloc, out));
	return 0;
}

int
vkutil_sets_allocate(struct gpu *g, VkDescriptorPool pool, VkDescriptorSetLayout layout, uint32_t n,
		     VkDescriptorSet *out)
{
	VkDescriptorSetLayout layouts[SETS_PER_CALL];
	for (uint32_t i = 0; i < SETS_PER_CALL; i++)
		layouts[i] = layout;
	for (uint32_t done = 0; done < n;) {
		uint32_t k = n - done < SETS_PER_CALL ? n - done : SETS_PER_CALL;
		VkDescriptorSetAllocateInfo ai = {VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
		ai.descriptorPool = pool;
		ai.descriptorSetCount = k;
		ai.pSetLayouts = layouts;
		VK_CHECK(vkAllocateDescriptorSets(g->device, &ai, out + done));
		done += k;
	}
	return 0;
}

void
vkutil_layouts_destroy(struct gpu *g, VkDescriptorPool *pool, VkPipelineLayout *layout,
		       VkDescriptorSetLayout *set_layout)
{
	if (*pool)
		vkDestroyDescriptorPool(g->device, *pool, &g->alloc);
	if (*layout)
		vkDestroyPipelineLayout(g->device, *layout, &g->alloc);
	if (*set_layout)
		vkDestroyDescriptorSetLayout(g->device, *set_layout, &g->alloc);
	*pool = VK_NULL_HANDLE;
	*layout = VK_NULL_HANDLE;
	*set_layout = VK_NULL_HANDLE;
}

void
vkutil_set_write(struct gpu *g, VkDescriptorSet set, const VkDescriptorType *types, uint32_t count,
		 const struct vkutil_desc *d)
{
	VkWriteDescriptorSet w[VKUTIL_BINDINGS_MAX];
	VkDescriptorBufferInfo bi[VKUTIL_BINDINGS_MAX];
	VkDescriptorImageInfo ii[VKUTIL_BINDINGS_MAX];
	VkWriteDescriptorSetAccelerationStructureKHR as[VKUTIL_BINDINGS_MAX];
	if (count > VKUTIL_BINDINGS_MAX)
		count = VKUTIL_BINDINGS_MAX; /* vkutil_set_layout_create refused such a layout */
	for (uint32_t i = 0; i < count; i++) {
		w[i] = (VkWriteDescriptorSet){VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
		w[i].dstSet = set;
		w[i].dstBinding = i;
		w[i].descriptorCount = 1;
		w[i].descriptorType = types[i];
		if (types[i] == VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR) {
			as[i] = (VkWriteDescriptorSetAccelerationStructureKHR){
				VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET_ACCELERATION_STRUCTURE_KHR};
			as[i].accelerationStructureCount = 1;
			as[i].pAccelerationStructures = &d[i].tlas;
			w[i].pNext = &as[i];
		} else if (types[i] == VK_DESCRIPTOR_TYPE_STORAGE_IMAGE) {
			ii[i] = (VkDescriptorImageInfo){VK_NULL_HANDLE, d[i].view, VK_IMAGE_LAYOUT_GENERAL};
			w[i].pImageInfo = &ii[i];
		} else if (types[i] == VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER) {
			w[i].pTexelBufferView = &d[i].texel;
		} else {
			bi[i] = (VkDescriptorBufferInfo){d[i].buffer, 0, VK_WHOLE_SIZE};
			w[i].pBufferInfo = &bi[i];
		}
	}
	vkUpdateDescriptorSets(g->device, count, w, 0, NULL);
}

void
vkutil_set_write_res(struct gpu *g, struct gpumem *m, VkDescriptorSet set, const VkDescriptorType *types,
		     uint32_t count, const uint32_t *res, VkAccelerationStructureKHR tlas, const VkBufferView *texel)
{
	struct vkutil_desc d[VKUTIL_BINDINGS_MAX] = {0};
	for (uint32_t i = 0; i < count && i < VKUTIL_BINDINGS_MAX; i++) {
		if (types[i] == VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR) {
			d[i].tlas = tlas;
			continue;
		}
		const struct gpumem_res *r = gpumem_get(m, res[i]);
		d[i].buffer = r->buffer;
		d[i].view = r->view;
		d[i].texel = texel ? texel[i] : VK_NULL_HANDLE;
	}
	vkutil_set_write(g, set, types, count, d);
}

/* >>pipelines */
int
vkutil_shader_module(struct gpu *g, const char *name, VkShaderModule *out)
{
	const struct shader_code *sc = shader_find(name);
	if (!sc)
		return err_fail(FAUST_EXIT_VULKAN, "shader '%s' is not built in", name);
	VkShaderModuleCreateInfo ci = {VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
	ci.codeSize = sc->size;
	ci.pCode = sc->words;
	VK_CHECK(vkCreateShaderModule(g->device, &ci, &g->alloc, out));
	return 0;
}

int
vkutil_compute_pipeline(struct gpu *g, const char *name, VkPipelineLayout layout, const VkSpecializationInfo *spec,
			VkPipeline *out)
{
	VkShaderModule mod = VK_NULL_HANDLE;
	TRY(vkutil_shader_module(g, name, &mod));
	VkComputePipelineCreateInfo ci = {VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
	ci.stage = (VkPipelineShaderStageCreateInfo){VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
	ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
	ci.stage.module = mod;
	ci.stage.pName = "main";
	ci.stage.pSpecializationInfo = spec;
	ci.layout = layout;
	VkResult r = vkCreateComputePipelines(g->device, VK_NULL_HANDLE, 1, &ci, &g->alloc, out);
	vkDestroyShaderModule(g->device, mod, &g->alloc); /* the pipeline keeps what it needs */
	VK_CHECK(r);
	return 0;
}

void
vkutil_pipeline_destroy(struct gpu *g, VkPipeline *p)
{
	if (*p)
		vkDestroyPipeline(g->device, *p, &g->alloc);
	*p = VK_NULL_HANDLE;
}

/* >>commands */
void
vkutil_dispatch(VkCommandBuffer cmd, VkPipeline pipe, VkPipelineLayout layout, VkDescriptorSet set, const void *push,
		uint32_t size, uint32_t width, uint32_t height)
{
	vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipe);
	vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 1, &set, 0, NULL);
	vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, size, push);
	vkCmdDispatch(cmd, (width + PT_WORKGROUP_X - 1) / PT_WORKGROUP_X, (height + PT_WORKGROUP_Y - 1) / PT_WORKGROUP_Y,
		      1);
}

void
vkutil_copy_image(VkCommandBuffer cmd, VkImage src, VkImage dst, uint32_t width, uint32_t height)
{
	VkImageCopy c = {0};
	c.srcSubresource = COLOR_LAYERS;
	c.dstSubresource = COLOR_LAYERS;
	c.extent = (VkExtent3D){width, height, 1};
	vkCmdCopyImage(cmd, src, VK_IMAGE_LAYOUT_GENERAL, dst, VK_IMAGE_LAYOUT_GENERAL, 1, &c);
}

void
vkutil_copy_image_to_buffer(VkCommandBuffer cmd, VkImage image, VkBuffer buffer, uint32_t width, uint32_t height)
{
	VkBufferImageCopy c = {0};
	c.imageSubresource = COLOR_LAYERS;
	c.imageExtent = (VkExtent3D){width, height, 1};
	vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_GENERAL, buffer, 1, &c);
}

void
vkutil_copy_buffer_to_image(VkCommandBuffer cmd, VkBuffer buffer, VkImage image, VkImageLayout layout, uint32_t width,
			    uint32_t height)
{
	VkBufferImageCopy c = {0};
	c.imageSubresource = COLOR_LAYERS;
	c.imageExtent = (VkExtent3D){width, height, 1};
	vkCmdCopyBufferToImage(cmd, buffer, image, layout, 1, &c);
}
