/* present.h: where frames go: a KMS display, VK_KHR_display, or nowhere.
 *
 * One small interface, the backend chosen at open:
 *   kms         libdrm/GBM (kms.c); frames reach the scanout buffer
 *               either by import (its PRIME dma-buf bound as a Vulkan buffer
 *               that the scale shader writes: zero copy) or by copy (the
 *               shader writes a host-visible buffer of the plan, the CPU
 *               copies it into the mapped scanout buffer)
 *   vk-display  VK_KHR_display (vkd.c): a display-plane surface and
 *               a FIFO swapchain; the shader writes a device buffer of
 *               vkd.c's own plan, copied into the swapchain image
 *   headless    offscreen: frames are rendered and dropped (soak, self-test)
 * The rendered image is scaled to the display with its aspect kept, on the
 * GPU (shaders/present.comp). Everything is set up before the first frame:
 * the copy buffer is part of the memory plan, imports happen at create.
 * Lifetime, in mirror order around the renderer: present_open (before it:
 * the plan needs the display size), present_create (after it),
 * present_frame per frame, present_destroy (before renderer_destroy: what
 * create made, which uses the renderer's buffers and command pool),
 * present_close (after it: what open made). Open and create are init steps
 * ("display", "presentation") for the test hook err_init_step.
 */
#ifndef FAUST_PRESENT_H
#define FAUST_PRESENT_H

#include "kms.h"
#include "vkd.h"
#include "renderer.h"

#define PRESENT_CHECK_S 0.5 /* how often the display is checked (kms: always, a hot-unplug fails no flip; vk-display: while lost) */

enum present_backend {
	PRESENT_AUTO = 0,
	PRESENT_KMS,
	PRESENT_VK_DISPLAY,
	PRESENT_HEADLESS,
};

enum present_route {
	PRESENT_ROUTE_NONE = 0,
	PRESENT_ROUTE_COPY,   /* shader -> host-visible buffer -> memcpy -> scanout */
	PRESENT_ROUTE_IMPORT, /* shader -> imported scanout dma-buf */
};

struct present_options {
	uint32_t backend;      /* enum present_backend */
	const char *card;
	const char *connector; /* NULL/"auto" */
	const char *mode;      /* NULL/"preferred", "WxH", "WxH@Hz" */
	uint32_t route;        /* PRESENT_ROUTE_NONE: automatic (import where PRIME works) */
};

struct present {
	uint32_t backend;
	uint32_t route;
	struct kms *kms;
	struct vkd *vkd;
	uint32_t width, height;  /* the display's */
	uint32_t rect[4];        /* where the image lands: x0, y0, w, h */
	struct gpu *g;
	VkDescriptorSetLayout set_layout;
	VkPipelineLayout layout;
	VkPipeline pipeline;
	VkDescriptorPool pool;
	VkDescriptorSet sets[KMS_BUFFERS_MAX];
	VkBuffer imported[KMS_BUFFERS_MAX];
	VkDeviceMemory imported_memory[KMS_BUFFERS_MAX];
	VkCommandBuffer cmd;
	VkFence fence;
	uint64_t frames;
	uint64_t lost_frames;    /* rendered while the display was gone */
	double next_check;       /* clock_now_s() of the next display check (kms: connector; vk-display: when lost) */
	bool display_lost;
};

const char *present_backend_name(uint32_t backend);
/* Opens the display (KMS, or VK_KHR_display with its swapchain); fills
 * width/height. auto: vk-display where the driver offers a display with a
 * mode, else kms. */
int present_open(struct present *p, arena *a, struct gpu *g, const struct present_options *o);
/* Letterbox rectangle for a src_w x src_h image on a dst_w x dst_h display. */
void present_fit(uint32_t src_w, uint32_t src_h, uint32_t dst_w, uint32_t dst_h, uint32_t rect[4]);
/* After renderer_create: pipeline, descriptor sets, imports. */
int present_create(struct present *p, struct renderer *r);
/* Scales the renderer's last output onto the display and flips. */
int present_frame(struct present *p, struct renderer *r);
/* "kms card0 Virtual-1 1280x800@75 gbm x2 prime atomic, import route" */
void present_describe(const struct present *p, char *buf, size_t cap);
/* Undoes present_create (its pipeline, descriptors, fence, imported
 * buffers, vkd_destroy); the swapchain was made with the display, before
 * the renderer, and stays with it until present_close. Safe on a partly
 * made or already destroyed p. */
void present_destroy(struct present *p);
/* present_destroy, then the display: swapchain, surface, KMS (the CRTC
 * found at start is restored). */
void present_close(struct present *p);

#endif
