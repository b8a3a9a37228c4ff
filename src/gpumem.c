/* gpumem.c: the device memory plan (see gpumem.h). */
#include "gpumem.h"

#include "err.h"

#include <string.h>

const char *
gpumem_pass_name(uint32_t pass)
{
	static const char *const names[] = {
#define X(id, text) [GPUMEM_PASS_##id] = text,
		GPUMEM_PASS_LIST(X)
#undef X
	};
	return pass < ARRAY_SIZE(names) ? names[pass] : "?";
}

void
gpumem_init(struct gpumem *m, struct gpu *g, arena *a, uint32_t max_resources)
{
	memset(m, 0, sizeof(*m));
	m->g = g;
	m->cap = max_resources;
	m->res = arena_push(a, struct gpumem_res, max_resources);
}

/* A new entry in the plan, or NULL (after a message) when it cannot take one. */
static struct gpumem_res *
new_res(struct gpumem *m, const char *name, uint32_t pass, uint32_t *id)
{
	if (m->allocated) {
		err_fail(FAUST_EXIT_MEMORY, "gpumem: '%s' declared after the plan was allocated", name);
		return NULL;
	}
	if (m->count == m->cap) {
		err_fail(FAUST_EXIT_MEMORY, "gpumem: more than %u resources planned", m->cap);
		return NULL;
	}
	*id = m->count;
	struct gpumem_res *r = &m->res[m->count++];
	memset(r, 0, sizeof(*r));
	strncpy(r->name, name, sizeof(r->name) - 1);
	r->pass = pass;
	return r;
}

static int
choose_type(struct gpumem *m, struct gpumem_res *r)
{
	r->type = gpu_memory_type(m->g, r->req.memoryTypeBits, r->want, r->prefer);
	if (r->type == UINT32_MAX)
		return err_fail(FAUST_EXIT_MEMORY, "gpumem: no memory type for '%s' (bits 0x%x, flags 0x%x)",
				r->name, r->req.memoryTypeBits, r->want);
	return 0;
}

/* A resource the device refuses to create (too large for it): name it and
 * the option that shrinks it, as well as the call, the result and file:line. */
static int
create_failed(const struct gpumem_res *r, VkResult vr, const char *call, const char *what, int line)
{
	if (vr != VK_ERROR_OUT_OF_DEVICE_MEMORY && vr != VK_ERROR_OUT_OF_HOST_MEMORY)
		return gpu_fail(vr, call, __FILE__, line);
	return err_fail(FAUST_EXIT_MEMORY, "%s failed: %s (%d) at %s:%d: the device cannot hold '%s' (%s): lower --size",
			call, gpu_result_name(vr), (int)vr, __FILE__, line, r->name, what);
}

int
gpumem_buffer(struct gpumem *m, const char *name, uint32_t pass, VkDeviceSize size,
	      VkBufferUsageFlags usage, VkMemoryPropertyFlags want, VkMemoryPropertyFlags prefer,
	      uint32_t *id)
{
	struct gpumem_res *r = new_res(m, name, pass, id);
	if (!r)
		return FAUST_EXIT_MEMORY;
	VkBufferCreateInfo bi = {VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
	bi.size = size ? size : 16; /* zero-sized buffers are invalid; keep the plan uniform */
	bi.usage = usage;
	bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
	VkResult vr = vkCreateBuffer(m->g->device, &bi, &m->g->alloc, &r->buffer);
	if (vr != VK_SUCCESS) {
		char what[48];
		snprintf(what, sizeof(what), "%.2f MiB", (double)bi.size / (1 << 20));
		return create_failed(r, vr, "vkCreateBuffer", what, __LINE__);
	}
	gpu_name(m->g, VK_OBJECT_TYPE_BUFFER, (uint64_t)r->buffer, r->name);
	vkGetBufferMemoryRequirements(m->g->device, r->buffer, &r->req);
	r->size = bi.size;
	r->usage = usage;
	r->want = want;
	r->prefer = prefer;
	return choose_type(m, r);
}

int
gpumem_image(struct gpumem *m, const char *name, uint32_t pass, VkFormat format, uint32_t w,
	     uint32_t h, VkImageUsageFlags usage, uint32_t *id)
{
	struct gpumem_res *r = new_res(m, name, pass, id);
	if (!r)
		return FAUST_EXIT_MEMORY;
	VkImageCreateInfo ii = {VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
	ii.imageType = VK_IMAGE_TYPE_2D;
	ii.format = format;
	ii.extent = (VkExtent3D){w, h, 1};
	ii.mipLevels = 1;
	ii.arrayLayers = 1;
	ii.samples = VK_SAMPLE_COUNT_1_BIT;
	ii.tiling = VK_IMAGE_TILING_OPTIMAL;
	ii.usage = usage;
	ii.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
	ii.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
	VkResult vr = vkCreateImage(m->g->device, &ii, &m->g->alloc, &r->image);
	if (vr != VK_SUCCESS) {
		char what[48];
		snprintf(what, sizeof(what), "a %ux%u image", w, h);
		return create_failed(r, vr, "vkCreateImage", what, __LINE__);
	}
	gpu_name(m->g, VK_OBJECT_TYPE_IMAGE, (uint64_t)r->image, r->name);
	vkGetImageMemoryRequirements(m->g->device, r->image, &r->req);
	r->is_image = true;
	r->format = format;
	r->width = w;
	r->height = h;
	r->size = r->req.size;
	r->want = 0;
	r->prefer = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
	return choose_type(m, r);
}

static VkDeviceSize
align_up(VkDeviceSize x, VkDeviceSize a)
{
	return (x + a - 1) / a * a;
}

void
gpumem_layout(struct gpumem *m)
{
	/* Buffers first, then images, in each type's block: linear and
	 * optimal resources then meet at one place only, which is aligned to
	 * bufferImageGranularity (Vulkan spec, "Buffer-Image Granularity"). */
	VkDeviceSize gran = m->g->props.limits.bufferImageGranularity;
	m->block_count = 0;
	for (uint32_t t = 0; t < m->g->mem_props.memoryTypeCount; t++) {
		struct gpumem_block b = {.type = t, .smallest = UINT64_MAX};
		VkDeviceSize at = 0;
		for (int pass_images = 0; pass_images < 2; pass_images++) {
			bool first = true;
			for (uint32_t i = 0; i < m->count; i++) {
				struct gpumem_res *r = &m->res[i];
				if (r->type != t || r->is_image != (pass_images == 1))
					continue;
				VkDeviceSize al = r->req.alignment;
				if (first && pass_images == 1 && at > 0 && gran > al)
					al = gran;
				first = false;
				at = align_up(at, al);
				r->offset = at;
				at += r->req.size;
				b.used += r->req.size;
				b.resources++;
				if (r->req.size < b.smallest)
					b.smallest = r->req.size;
				if (r->req.size > b.largest)
					b.largest = r->req.size;
			}
		}
		if (b.resources == 0)
			continue;
		b.size = at;
		m->blocks[m->block_count++] = b;
	}
}

int
gpumem_allocate(struct gpumem *m)
{
	struct gpu *g = m->g;
	gpumem_layout(m);
	VkDeviceSize total = 0;
	for (uint32_t i = 0; i < m->block_count; i++)
		total += m->blocks[i].size;
	if (m->budget && total > m->budget)
		return err_fail(FAUST_EXIT_MEMORY,
				"device memory plan needs %.2f MiB, over the budget of %.2f MiB by %.2f MiB; "
				"nothing was allocated (try a smaller --size or fewer --iterations; "
				"faust memreport shows the plan)",
				(double)total / 1048576.0, (double)m->budget / 1048576.0,
				(double)(total - m->budget) / 1048576.0);
	for (uint32_t i = 0; i < m->block_count; i++) {
		struct gpumem_block *b = &m->blocks[i];
		VkMemoryAllocateFlagsInfo fi = {VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO};
		fi.flags = VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT;
		VkMemoryAllocateInfo ai = {VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, &fi};
		ai.allocationSize = b->size;
		ai.memoryTypeIndex = b->type;
		VkResult r = vkAllocateMemory(g->device, &ai, &g->alloc, &b->memory);
		g->device_allocations += r == VK_SUCCESS;
		if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
			return err_fail(FAUST_EXIT_MEMORY,
					"the device ran out of memory allocating block %u (type %u, %.2f MiB) "
					"of a %.2f MiB plan (%s); try a smaller --size or fewer --iterations",
					i, b->type, (double)b->size / 1048576.0, (double)total / 1048576.0,
					gpu_result_name(r));
		VK_CHECK(r);
		if (g->mem_props.memoryTypes[b->type].propertyFlags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT)
			VK_CHECK(vkMapMemory(g->device, b->memory, 0, VK_WHOLE_SIZE, 0, &b->map));
	}
	m->allocated = true;
	for (uint32_t i = 0; i < m->count; i++) {
		struct gpumem_res *r = &m->res[i];
		struct gpumem_block *b = NULL;
		for (uint32_t k = 0; k < m->block_count; k++)
			if (m->blocks[k].type == r->type)
				b = &m->blocks[k];
		if (!b)
			return err_fail(FAUST_EXIT_MEMORY, "gpumem: '%s' has no block", r->name);
		if (b->map)
			r->map = (uint8_t *)b->map + r->offset;
		if (r->is_image) {
			VK_CHECK(vkBindImageMemory(g->device, r->image, b->memory, r->offset));
			VkImageViewCreateInfo vi = {VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
			vi.image = r->image;
			vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
			vi.format = r->format;
			vi.subresourceRange.aspectMask =
				(r->format == VK_FORMAT_D32_SFLOAT || r->format == VK_FORMAT_D16_UNORM)
					? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
			vi.subresourceRange.levelCount = 1;
			vi.subresourceRange.layerCount = 1;
			VK_CHECK(vkCreateImageView(g->device, &vi, &g->alloc, &r->view));
		} else {
			VK_CHECK(vkBindBufferMemory(g->device, r->buffer, b->memory, r->offset));
			if (!(r->usage & VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT))
				continue;
			VkBufferDeviceAddressInfo ai = {VK_STRUCTURE_TYPE_BUFFER_DEVICE_ADDRESS_INFO};
			ai.buffer = r->buffer;
			r->address = vkGetBufferDeviceAddress(g->device, &ai);
		}
	}
	return 0;
}

void
gpumem_finish(struct gpumem *m)
{
	struct gpu *g = m->g;
	for (uint32_t i = m->count; i-- > 0;) {
		struct gpumem_res *r = &m->res[i];
		if (r->view)
			vkDestroyImageView(g->device, r->view, &g->alloc);
		if (r->image)
			vkDestroyImage(g->device, r->image, &g->alloc);
		if (r->buffer)
			vkDestroyBuffer(g->device, r->buffer, &g->alloc);
	}
	for (uint32_t i = m->block_count; i-- > 0;)
		if (m->blocks[i].memory)
			vkFreeMemory(g->device, m->blocks[i].memory, &g->alloc);
	m->count = 0;
	m->block_count = 0;
	m->allocated = false;
}
