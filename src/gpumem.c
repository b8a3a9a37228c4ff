/* gpumem.c: the device memory plan (see gpumem.h). */
#include "gpumem.h"

#include "err.h"
#include "vkutil.h"

#include <string.h>

const char *
gpumem_pass_name(uint32_t pass)
{
	static const char *const names[] = {GPUMEM_PASS_LIST(X_NAME)};
	return NAME_AT(names, pass);
}

const char *
gpumem_step_name(uint32_t step)
{
	static const char *const names[] = {GPUMEM_STEP_LIST(X_NAME)};
	return NAME_AT(names, step);
}

void
gpumem_init(struct gpumem *m, struct gpu *g, arena *a, uint32_t max_resources)
{
	memset(m, 0, sizeof(*m));
	m->g = g;
	m->cap = max_resources;
	m->res = arena_push(a, struct gpumem_res, max_resources);
	m->order = arena_push(a, uint32_t, max_resources);
}

void
gpumem_why(struct gpumem *m, uint32_t id, const char *why)
{
	m->res[id].why = why;
}

void
gpumem_optional(struct gpumem *m, uint32_t id, const char *trade)
{
	m->res[id].trade = trade;
}

void
gpumem_use(struct gpumem *m, uint32_t id, uint32_t writes, uint32_t reads, bool across)
{
	struct gpumem_res *r = &m->res[id];
	r->writes = writes;
	r->reads = reads;
	uint32_t all = writes | reads;
	r->frames = across || all == 0 || m->no_sharing;
	r->first = 0;
	r->last = GPUMEM_STEP_COUNT - 1;
	r->enter = GPUMEM_STEP_COUNT;
	if (r->frames)
		return;
	while (!(all & (1u << r->first)))
		r->first++;
	while (!(all & (1u << r->last)))
		r->last--;
	/* used at upload and in every frame (the AS scratch): each frame takes
	 * the memory over at its first step in the frame */
	for (uint32_t s = GPUMEM_STEP_UPLOAD + 1; s < GPUMEM_STEP_COUNT && r->enter == GPUMEM_STEP_COUNT; s++)
		if (all & (1u << s))
			r->enter = s;
}

bool
gpumem_overlap(const struct gpumem_res *a, const struct gpumem_res *b)
{
	if (a->frames || b->frames)
		return true;
	return a->first <= b->last && b->first <= a->last;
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
	r->frames = true; /* until gpumem_use says otherwise */
	r->last = GPUMEM_STEP_COUNT - 1;
	r->enter = GPUMEM_STEP_COUNT;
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

/* Lowest offset >= base (aligned to al) where r fits beside the resources
 * already placed (placed[0..n)) that are live in a step r is live in. */
static VkDeviceSize
first_fit(const struct gpumem *m, const struct gpumem_res *r, VkDeviceSize size, const uint32_t *placed, uint32_t n,
	  VkDeviceSize base, VkDeviceSize al, VkDeviceSize gran)
{
	VkDeviceSize at = align_up(base, al);
	for (;;) {
		/* the nearest end among what is in the way; none: it fits here */
		VkDeviceSize next = UINT64_MAX;
		for (uint32_t k = 0; k < n; k++) {
			const struct gpumem_res *q = &m->res[placed[k]];
			VkDeviceSize qend = align_up(q->offset + q->req.size, gran);
			if (gpumem_overlap(r, q) && q->offset < at + size && at < qend && qend < next)
				next = qend;
		}
		if (next == UINT64_MAX)
			return at;
		at = align_up(next, al);
	}
}

static void
layout_blocks(struct gpumem *m)
{
	/* Across-frame resources first: buffers, then images, in each type's
	 * block: linear and optimal resources then meet at one place only,
	 * which is aligned to bufferImageGranularity (Vulkan spec,
	 * "Buffer-Image Granularity"). Then the per-frame resources, largest
	 * first, each at the lowest offset where nothing live in its steps
	 * lies; every one of them starts and ends on a granularity boundary,
	 * so a buffer and an image that are live together never share a page. */
	VkDeviceSize gran = m->g->props.limits.bufferImageGranularity;
	if (gran == 0)
		gran = 1;
	m->block_count = 0;
	for (uint32_t i = 0; i < m->count; i++)
		m->res[i].shared = false;
	for (uint32_t t = 0; t < m->g->mem_props.memoryTypeCount; t++) {
		struct gpumem_block b = {.type = t, .smallest = UINT64_MAX};
		VkDeviceSize at = 0;
		for (int pass_images = 0; pass_images < 2; pass_images++) {
			bool first = true;
			for (uint32_t i = 0; i < m->count; i++) {
				struct gpumem_res *r = &m->res[i];
				if (r->type != t || r->dropped || !r->frames || r->is_image != (pass_images == 1))
					continue;
				VkDeviceSize al = r->req.alignment;
				if (first && pass_images == 1 && at > 0 && gran > al)
					al = gran;
				first = false;
				at = align_up(at, al);
				r->offset = at;
				at += r->req.size;
			}
		}
		/* per-frame resources, by size, largest first (stable: by index) */
		uint32_t n = 0;
		for (uint32_t i = 0; i < m->count; i++) {
			const struct gpumem_res *r = &m->res[i];
			if (r->type != t || r->dropped || r->frames)
				continue;
			uint32_t k = n++;
			while (k > 0 && m->res[m->order[k - 1]].req.size < r->req.size) {
				m->order[k] = m->order[k - 1];
				k--;
			}
			m->order[k] = i;
		}
		VkDeviceSize base = n ? align_up(at, gran) : at, end = at;
		for (uint32_t k = 0; k < n; k++) {
			struct gpumem_res *r = &m->res[m->order[k]];
			VkDeviceSize al = r->req.alignment > gran ? r->req.alignment : gran;
			r->offset = first_fit(m, r, r->req.size, m->order, k, base, al, gran);
			if (r->offset + r->req.size > end)
				end = r->offset + r->req.size;
		}
		for (uint32_t k = 0; k < n; k++)
			for (uint32_t j = k + 1; j < n; j++) {
				struct gpumem_res *a = &m->res[m->order[k]], *c = &m->res[m->order[j]];
				if (a->offset < c->offset + c->req.size && c->offset < a->offset + a->req.size)
					a->shared = c->shared = true;
			}
		for (uint32_t i = 0; i < m->count; i++) {
			const struct gpumem_res *r = &m->res[i];
			if (r->type != t || r->dropped)
				continue;
			b.used += r->req.size;
			b.resources++;
			if (r->req.size < b.smallest)
				b.smallest = r->req.size;
			if (r->req.size > b.largest)
				b.largest = r->req.size;
		}
		if (b.resources == 0)
			continue;
		for (uint32_t s = 0; s < GPUMEM_STEP_COUNT; s++) {
			VkDeviceSize live = 0;
			for (uint32_t i = 0; i < m->count; i++) {
				const struct gpumem_res *r = &m->res[i];
				if (r->type == t && !r->dropped && (r->frames || (r->first <= s && s <= r->last)))
					live += r->req.size;
			}
			if (live > b.peak)
				b.peak = live;
		}
		b.size = end;
		m->blocks[m->block_count++] = b;
	}
}

static VkDeviceSize
blocks_total(const struct gpumem *m)
{
	VkDeviceSize total = 0;
	for (uint32_t i = 0; i < m->block_count; i++)
		total += m->blocks[i].size;
	return total;
}

void
gpumem_layout(struct gpumem *m)
{
	/* speed trades first in, and out again where the plan with them is
	 * over the budget */
	bool optional = false;
	for (uint32_t i = 0; i < m->count; i++) {
		m->res[i].dropped = false;
		optional |= m->res[i].trade != NULL;
	}
	layout_blocks(m);
	if (!optional || !(m->drop_optional || (m->budget && blocks_total(m) > m->budget)))
		return;
	for (uint32_t i = 0; i < m->count; i++)
		m->res[i].dropped = m->res[i].trade != NULL;
	layout_blocks(m);
}

void
gpumem_acquire(struct gpumem *m, VkCommandBuffer cmd, uint32_t step)
{
	/* whatever used this memory before (earlier in this frame, or in the
	 * last) is done with it; the old contents are garbage, so UNDEFINED */
	const VkPipelineStageFlags all = VK_PIPELINE_STAGE_ALL_COMMANDS_BIT;
	const VkAccessFlags rw = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
	bool buffers = false;
	for (uint32_t i = 0; i < m->count; i++) {
		const struct gpumem_res *r = &m->res[i];
		if (!r->shared || r->enter != step)
			continue;
		if (!r->is_image)
			buffers = true;
		else if (r->format != VK_FORMAT_D32_SFLOAT && r->format != VK_FORMAT_D16_UNORM) /* the render pass's */
			vkutil_image_barrier(cmd, r->image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL, all, rw, all,
					     rw);
	}
	if (buffers)
		vkutil_barrier(cmd, all, rw, all, rw);
}

int
gpumem_allocate(struct gpumem *m)
{
	struct gpu *g = m->g;
	gpumem_layout(m);
	VkDeviceSize total = blocks_total(m);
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
		/* addresses only for the pipeline tracer (SBT, BLAS inputs): the compute one needs no feature */
		VkMemoryAllocateInfo ai = {VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, g->has_rt ? &fi : NULL};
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
		if (r->dropped)
			continue; /* never bound: its owner took the other path */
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
