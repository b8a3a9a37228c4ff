/* present.c: the presentation backends behind one interface (see present.h). */
#include "present.h"

#include "clock.h"
#include "err.h"
#include "shared.h"
#include "vkutil.h"

#include <string.h>
#include <unistd.h>

const char *
present_backend_name(uint32_t backend)
{
	static const char *const names[] = {
		[PRESENT_AUTO] = "auto", [PRESENT_KMS] = "kms", [PRESENT_VK_DISPLAY] = "vk-display",
		[PRESENT_HEADLESS] = "headless"};
	return NAME_AT(names, backend);
}

void
present_fit(uint32_t src_w, uint32_t src_h, uint32_t dst_w, uint32_t dst_h, uint32_t rect[4])
{
	/* the largest src-aspect rectangle inside dst, centred */
	uint64_t w = dst_w, h = (uint64_t)dst_w * src_h / src_w;
	if (h > dst_h) {
		h = dst_h;
		w = (uint64_t)dst_h * src_w / src_h;
	}
	rect[0] = (uint32_t)((dst_w - w) / 2);
	rect[1] = (uint32_t)((dst_h - h) / 2);
	rect[2] = (uint32_t)w;
	rect[3] = (uint32_t)h;
}

static int
open_backend(struct present *p, arena *a, struct gpu *g, const struct present_options *o)
{
	memset(p, 0, sizeof(*p));
	p->g = g;
	p->backend = o->backend;
	if (p->backend == PRESENT_HEADLESS)
		return 0;
	if (p->backend == PRESENT_VK_DISPLAY || p->backend == PRESENT_AUTO) {
		/* auto: lavapipe has no VK_KHR_display, and drivers that have it
		 * may list no display (not DRM master): then KMS through libdrm */
		struct vkd_options vo = {.card = o->card, .connector = o->connector, .mode = o->mode,
					 .probe = p->backend == PRESENT_AUTO};
		int st = vkd_open(a, g, &vo, &p->vkd);
		if (st != VKD_UNAVAILABLE) {
			p->backend = PRESENT_VK_DISPLAY;
			if (st == 0)
				vkd_size(p->vkd, &p->width, &p->height);
			return st;
		}
	}
	p->backend = PRESENT_KMS;
	struct kms_options ko = {.card = o->card, .connector = o->connector, .mode = o->mode, .buffers = 2};
	TRY(kms_open(a, &ko, &p->kms));
	const struct kms_buffer *b0 = kms_get_buffer(p->kms, 0);
	p->width = b0->width;
	p->height = b0->height;
	bool prime = true;
	for (uint32_t i = 0; i < kms_buffer_count(p->kms); i++)
		prime &= kms_get_buffer(p->kms, i)->dmabuf_fd >= 0;
	p->route = o->route ? o->route
			    : (prime && g->has_dmabuf_import ? PRESENT_ROUTE_IMPORT : PRESENT_ROUTE_COPY);
	if (p->route == PRESENT_ROUTE_IMPORT && (!prime || !g->has_dmabuf_import))
		return err_fail(FAUST_EXIT_DISPLAY, "--present-route import: %s",
				!prime ? "the display driver cannot export its buffers (no PRIME)"
				       : "the Vulkan driver cannot import dma-bufs");
	return 0;
}

int
present_open(struct present *p, arena *a, struct gpu *g, const struct present_options *o)
{
	TRY(open_backend(p, a, g, o));
	return err_init_step("display", FAUST_EXIT_DISPLAY);
}

/* Binds a scanout buffer's dma-buf as a Vulkan storage buffer. The memory is
 * the display's, not the plan's: importing allocates nothing on the device. */
static int
import_buffer(struct present *p, uint32_t i)
{
	struct gpu *g = p->g;
	const struct kms_buffer *b = kms_get_buffer(p->kms, i);
	VkExternalMemoryBufferCreateInfo ext = {VK_STRUCTURE_TYPE_EXTERNAL_MEMORY_BUFFER_CREATE_INFO};
	ext.handleTypes = VK_EXTERNAL_MEMORY_HANDLE_TYPE_DMA_BUF_BIT_EXT;
	VkBufferCreateInfo bi = {VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO, &ext};
	bi.size = (VkDeviceSize)b->stride * b->height;
	bi.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
	VK_CHECK(vkCreateBuffer(g->device, &bi, &g->alloc, &p->imported[i]));
	VkMemoryRequirements req;
	vkGetBufferMemoryRequirements(g->device, p->imported[i], &req);
	VkMemoryFdPropertiesKHR fdp = {VK_STRUCTURE_TYPE_MEMORY_FD_PROPERTIES_KHR};
	VK_CHECK(g->vkGetMemoryFdPropertiesKHR(g->device, VK_EXTERNAL_MEMORY_HANDLE_TYPE_DMA_BUF_BIT_EXT,
					       b->dmabuf_fd, &fdp));
	uint32_t type = gpu_memory_type(g, req.memoryTypeBits & fdp.memoryTypeBits, 0, 0);
	if (type == UINT32_MAX)
		return err_fail(FAUST_EXIT_DISPLAY, "scanout buffer %u: no memory type can import its dma-buf", i);
	/* Vulkan takes ownership of the fd it imports: give it a duplicate */
	int fd = dup(b->dmabuf_fd);
	if (fd < 0)
		return err_fail(FAUST_EXIT_DISPLAY, "dup of scanout dma-buf failed");
	VkImportMemoryFdInfoKHR imp = {VK_STRUCTURE_TYPE_IMPORT_MEMORY_FD_INFO_KHR};
	imp.handleType = VK_EXTERNAL_MEMORY_HANDLE_TYPE_DMA_BUF_BIT_EXT;
	imp.fd = fd;
	VkMemoryAllocateInfo ai = {VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, &imp};
	ai.allocationSize = req.size > bi.size ? req.size : bi.size;
	ai.memoryTypeIndex = type;
	VkResult r = vkAllocateMemory(g->device, &ai, &g->alloc, &p->imported_memory[i]);
	g->device_allocations += r == VK_SUCCESS;
	if (r != VK_SUCCESS) {
		close(fd);
		return gpu_fail(r, "vkAllocateMemory(import dma-buf)", __FILE__, __LINE__);
	}
	VK_CHECK(vkBindBufferMemory(g->device, p->imported[i], p->imported_memory[i], 0));
	return 0;
}

/* present.comp's set: the rendered image, the words it writes */
static const VkDescriptorType binding_types[] = {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER};

static int
create_backend(struct present *p, struct renderer *r)
{
	struct gpu *g = p->g;
	if (p->backend != PRESENT_KMS && p->backend != PRESENT_VK_DISPLAY)
		return 0;
	present_fit(r->o.width, r->o.height, p->width, p->height, p->rect);
	uint32_t n = p->kms ? kms_buffer_count(p->kms) : 1;
	if (p->route == PRESENT_ROUTE_IMPORT)
		for (uint32_t i = 0; i < n; i++)
			TRY(import_buffer(p, i));
	if (p->vkd)
		TRY(vkd_create(p->vkd, gpumem_get(&r->gm, r->present_copy)->buffer));

	TRY(vkutil_set_layout_create(g, binding_types, ARRAY_SIZE(binding_types), VK_SHADER_STAGE_COMPUTE_BIT,
				     &p->set_layout));
	TRY(vkutil_pipeline_layout_create(g, p->set_layout, sizeof(struct PresentPush), VK_SHADER_STAGE_COMPUTE_BIT,
					  &p->layout));
	TRY(vkutil_compute_pipeline(g, "present_comp", p->layout, NULL, &p->pipeline));
	TRY(vkutil_pool_create(g, binding_types, ARRAY_SIZE(binding_types), KMS_BUFFERS_MAX, &p->pool));
	TRY(vkutil_sets_allocate(g, p->pool, p->set_layout, n, p->sets));
	for (uint32_t i = 0; i < n; i++) {
		const struct vkutil_desc d[ARRAY_SIZE(binding_types)] = {
			{.view = gpumem_get(&r->gm, r->output)->view},
			{.buffer = p->route == PRESENT_ROUTE_IMPORT ? p->imported[i]
								    : gpumem_get(&r->gm, r->present_copy)->buffer},
		};
		vkutil_set_write(g, p->sets[i], binding_types, ARRAY_SIZE(binding_types), d);
	}
	VkCommandBufferAllocateInfo ai = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
	ai.commandPool = r->cmd_pool;
	ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
	ai.commandBufferCount = 1;
	VK_CHECK(vkAllocateCommandBuffers(g->device, &ai, &p->cmd));
	VkFenceCreateInfo fci = {VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
	VK_CHECK(vkCreateFence(g->device, &fci, &g->alloc, &p->fence));
	return 0;
}

int
present_create(struct present *p, struct renderer *r)
{
	TRY(create_backend(p, r));
	return err_init_step("presentation", FAUST_EXIT_VULKAN);
}

/* Begins p->cmd with the scale shader writing set i's buffer. */
static int
record_scale(struct present *p, struct renderer *r, uint32_t i, uint32_t stride_words, uint32_t swap_rb,
	     uint32_t or_mask)
{
	VK_CHECK(vkResetCommandBuffer(p->cmd, 0));
	VkCommandBufferBeginInfo bi = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
	bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
	VK_CHECK(vkBeginCommandBuffer(p->cmd, &bi));
	/* the renderer's resolve wrote the output image in an earlier submission */
	vkutil_barrier(p->cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
		       VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
	const struct PresentPush push = {{r->o.width, r->o.height, p->width, p->height},
					 {p->rect[0], p->rect[1], p->rect[2], p->rect[3]},
					 {stride_words, swap_rb, or_mask, 0}};
	vkutil_dispatch(p->cmd, p->pipeline, p->layout, p->sets[i], &push, sizeof(push), p->width, p->height);
	return 0;
}

/* Scale shader into buffer slot i's target; waits for it. */
static int
scale_to(struct present *p, struct renderer *r, uint32_t i)
{
	struct gpu *g = p->g;
	const struct kms_buffer *kb = kms_get_buffer(p->kms, i);
	TRY(record_scale(p, r, i, p->route == PRESENT_ROUTE_IMPORT ? kb->stride / 4 : p->width, 0, 0));
	vkutil_barrier(p->cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
		       VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
	VK_CHECK(vkEndCommandBuffer(p->cmd));
	VkSubmitInfo si = {VK_STRUCTURE_TYPE_SUBMIT_INFO};
	si.commandBufferCount = 1;
	si.pCommandBuffers = &p->cmd;
	VK_CHECK(vkQueueSubmit(g->queue, 1, &si, p->fence));
	VK_CHECK(vkWaitForFences(g->device, 1, &p->fence, VK_TRUE, UINT64_MAX));
	VK_CHECK(vkResetFences(g->device, 1, &p->fence));
	if (p->route == PRESENT_ROUTE_COPY) {
		const uint8_t *src = gpumem_get(&r->gm, r->present_copy)->map;
		uint8_t *dst = kb->map;
		for (uint32_t y = 0; y < p->height; y++)
			memcpy(dst + (size_t)y * kb->stride, src + (size_t)y * p->width * 4, (size_t)p->width * 4);
	}
	return 0;
}

/* One frame onto the VK_KHR_display swapchain; a lost display is kept
 * trying like KMS's. */
static int
vkd_frame(struct present *p, struct renderer *r)
{
	if (p->display_lost) {
		p->lost_frames++;
		double now = clock_now_s();
		if (now < p->next_check)
			return 0;
		p->next_check = now + PRESENT_CHECK_S;
		int back = vkd_check_display(p->vkd);
		if (back == VKD_DISPLAY_LOST)
			return 0;
		TRY(back);
		err_fail(0, "display is back after %llu frames", (unsigned long long)p->lost_frames);
		p->display_lost = false;
	}
	uint32_t image = 0, swap_rb, or_mask;
	int st = vkd_acquire(p->vkd, &image);
	if (st == 0) {
		vkd_word_format(p->vkd, &swap_rb, &or_mask);
		TRY(record_scale(p, r, 0, p->width, swap_rb, or_mask));
		vkd_record_copy(p->vkd, p->cmd, image);
		VK_CHECK(vkEndCommandBuffer(p->cmd));
		st = vkd_submit_present(p->vkd, p->cmd, p->fence, image);
		p->frames += st == 0;
	}
	if (st == VKD_DISPLAY_LOST) {
		p->display_lost = true;
		p->lost_frames = 0;
		return 0;
	}
	return st;
}

int
present_frame(struct present *p, struct renderer *r)
{
	if (p->backend == PRESENT_VK_DISPLAY)
		return vkd_frame(p, r);
	if (p->backend != PRESENT_KMS)
		return 0;
	/* the connector's state every PRESENT_CHECK_S: a display unplugged
	 * while its CRTC still scans out fails no flip, so flips alone would
	 * not notice; back, it gets a new modeset */
	double now = clock_now_s();
	bool due = now >= p->next_check;
	if (due)
		p->next_check = now + PRESENT_CHECK_S;
	if (p->display_lost) {
		p->lost_frames++;
		if (!due || kms_check_display(p->kms) != 0)
			return 0;
		err_fail(0, "display is back after %llu frames", (unsigned long long)p->lost_frames);
		p->display_lost = false;
	} else if (due && kms_check_display(p->kms) == KMS_DISPLAY_LOST) {
		p->display_lost = true;
		p->lost_frames = 0;
		return 0;
	}
	uint32_t i = kms_next_buffer(p->kms);
	TRY(scale_to(p, r, i));
	int st = kms_present(p->kms, i);
	if (st == KMS_DISPLAY_LOST) {
		/* keep rendering: the kiosk must come back by itself */
		p->display_lost = true;
		p->lost_frames = 0;
		return 0;
	}
	TRY(st);
	p->frames++;
	return 0;
}

void
present_describe(const struct present *p, char *buf, size_t cap)
{
	if (p->backend == PRESENT_VK_DISPLAY && p->vkd) {
		char v[200];
		vkd_describe(p->vkd, v, sizeof(v));
		snprintf(buf, cap, "vk-display %s, image %ux%u at %u,%u", v, p->rect[2], p->rect[3], p->rect[0],
			 p->rect[1]);
		return;
	}
	if (p->backend != PRESENT_KMS) {
		snprintf(buf, cap, "%s", present_backend_name(p->backend));
		return;
	}
	char k[160];
	kms_describe(p->kms, k, sizeof(k));
	snprintf(buf, cap, "kms %s, %s route, image %ux%u at %u,%u", k,
		 p->route == PRESENT_ROUTE_IMPORT ? "import (zero-copy)" : "copy", p->rect[2], p->rect[3], p->rect[0],
		 p->rect[1]);
}

void
present_destroy(struct present *p)
{
	struct gpu *g = p->g;
	if (!g || !g->device)
		return;
	vkDeviceWaitIdle(g->device);
	vkd_destroy(p->vkd); /* what vkd_create made, before the renderer goes */
	if (p->fence)
		vkDestroyFence(g->device, p->fence, &g->alloc);
	vkutil_pipeline_destroy(g, &p->pipeline);
	vkutil_layouts_destroy(g, &p->pool, &p->layout, &p->set_layout);
	for (uint32_t i = KMS_BUFFERS_MAX; i-- > 0;) {
		if (p->imported[i])
			vkDestroyBuffer(g->device, p->imported[i], &g->alloc);
		if (p->imported_memory[i])
			vkFreeMemory(g->device, p->imported_memory[i], &g->alloc);
		p->imported[i] = VK_NULL_HANDLE;
		p->imported_memory[i] = VK_NULL_HANDLE;
	}
	p->fence = VK_NULL_HANDLE;
}

void
present_close(struct present *p)
{
	present_destroy(p);
	vkd_close(p->vkd);
	if (p->kms) {
		kms_wait(p->kms);
		kms_close(p->kms);
	}
	memset(p, 0, sizeof(*p));
}
