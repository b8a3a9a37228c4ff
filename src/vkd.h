/* vkd.h: show frames through VK_KHR_display: a display-plane
 * surface and a FIFO swapchain, no window system and no libdrm page flips.
 *
 *   vkd_open      lists the displays, their modes and planes, picks them
 *                 (vkd_select.h), creates the display-plane surface, checks
 *                 the queue can present to it, picks the format and creates
 *                 the swapchain. Where the driver lists no display, fails a
 *                 display call with VK_ERROR_INITIALIZATION_FAILED, or the
 *                 display is held (VK_ERROR_NATIVE_WINDOW_IN_USE_KHR), it takes
 *                 the display through VK_EXT_acquire_drm_display with a
 *                 libdrm fd (--card, else the /dev/dri/card* of this device)
 *   vkd_create    takes the renderer's planned display-sized buffer
 *                 (device-local, render_options.display_device_copy):
 *                 present.comp writes XRGB8888 words there, the frame
 *                 copies them into the swapchain image, which needs only
 *                 TRANSFER_DST usage; creates the semaphores
 *   vkd_acquire, vkd_record_copy, vkd_submit_present: one frame, waited
 *                 for with the caller's fence
 *   vkd_destroy   the mirror of vkd_create, before the renderer goes: the
 *                 semaphore, and forgets the renderer's buffer
 *   vkd_close     the mirror of vkd_open, after the renderer: destroys the
 *                 swapchain (recreated in place while running, never
 *                 resized) and surface, releases an acquired display,
 *                 closes the fd
 * Out of date or suboptimal: the swapchain is recreated (vkDeviceWaitIdle,
 * oldSwapchain) at the same size, into the same plan: nothing faust owns is
 * allocated; the driver's host allocations go to the arena's heap. A lost
 * surface, a size change or an acquire that waits over 1 s: VKD_DISPLAY_LOST,
 * logged once; vkd_check_display rebuilds the surface and swapchain.
 * Lifetime: struct vkd lives in the arena given to vkd_open.
 */
#ifndef FAUST_VKD_H
#define FAUST_VKD_H

#include "gpu.h"
#include "kms.h"

#define VKD_IMAGES_MAX 8
/* like KMS_DISPLAY_LOST: not an exit code, the caller keeps rendering */
#define VKD_DISPLAY_LOST KMS_DISPLAY_LOST
/* vkd_open with probe: no display here, nothing printed (auto tries kms) */
#define VKD_UNAVAILABLE 65

struct vkd_options {
	const char *card;      /* for VK_EXT_acquire_drm_display; NULL: the device's card */
	const char *connector; /* matched against displayName; NULL/"auto": first display with a mode */
	const char *mode;      /* NULL/"preferred", "WxH", "WxH@Hz" */
	bool probe;            /* --present auto: VKD_UNAVAILABLE instead of an error */
};

struct vkd;

/* Returns 0, VKD_UNAVAILABLE (probe only), FAUST_EXIT_DISPLAY (no
 * VK_KHR_display, no display, no mode, plane or format: one line saying
 * which), FAUST_EXIT_USAGE (bad mode text) or a Vulkan failure's code. */
int vkd_open(arena *a, struct gpu *g, const struct vkd_options *o, struct vkd **out);
void vkd_size(const struct vkd *v, uint32_t *width, uint32_t *height);
/* present.comp's push constants for this format: red in the low byte, and
 * the bits OR-ed into every word (opaque alpha). */
void vkd_word_format(const struct vkd *v, uint32_t *swap_rb, uint32_t *or_mask);
/* words: the buffer present.comp writes (display width x height words,
 * TRANSFER_SRC), from the renderer's plan. */
int vkd_create(struct vkd *v, VkBuffer words);
/* Undoes vkd_create (waits for the device first); NULL or not created: nothing. */
void vkd_destroy(struct vkd *v);
/* Next swapchain image into *image. 0, VKD_DISPLAY_LOST or a failure. */
int vkd_acquire(struct vkd *v, uint32_t *image);
/* After the scale dispatch in cmd: buffer -> image, layout for present. */
void vkd_record_copy(struct vkd *v, VkCommandBuffer cmd, uint32_t image);
/* Submits cmd (ended) waiting for the acquire, waits for fence, presents.
 * 0, VKD_DISPLAY_LOST or a failure. */
int vkd_submit_present(struct vkd *v, VkCommandBuffer cmd, VkFence fence, uint32_t image);
/* Rebuilds surface and swapchain: 0 if the display is back, else VKD_DISPLAY_LOST. */
int vkd_check_display(struct vkd *v);
/* "DELL U2415 (DP-1) 1920x1200@59.950, plane 0 stack 0, 3 images B8G8R8A8_UNORM, acquired card0" */
void vkd_describe(const struct vkd *v, char *buf, size_t cap);
void vkd_close(struct vkd *v);

#endif
