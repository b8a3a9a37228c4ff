/* kms.h: show CPU-written frames on a KMS display through libdrm.
 *
 * For devices without VK_KHR_display (lavapipe): faust writes each frame
 * into a linear XRGB8888 scanout buffer and flips it onto a CRTC.
 *
 *   kms_open       opens the card, becomes DRM master, picks connector, mode,
 *                  CRTC and plane (kms_select.h), allocates 2 or 3 scanout
 *                  buffers (GBM bo, SCANOUT|LINEAR, where libgbm has a backend
 *                  for the card; dumb buffers otherwise), exports each as a
 *                  PRIME dma-buf where the driver allows, maps them for writes
 *   kms_present    the first call sets the mode (an atomic commit when
 *                  DRM_CLIENT_CAP_ATOMIC works, else drmModeSetCrtc); later
 *                  calls wait (poll + drmHandleEvent, 1 s timeout) for the
 *                  previous flip's event, then queue a page flip: frames are
 *                  paced by the display
 *   kms_close      puts back the CRTC (mode, fb, position) found at open, frees
 *                  the buffers, drops master
 *
 * Environment, for tests: FAUST_KMS_ALLOC=dumb|gbm forces the allocator,
 * FAUST_KMS_LEGACY=1 skips atomic.
 * Does not: scale (the buffers have the mode's size; the caller fills them),
 * convert formats, or talk to Vulkan (the caller may import dmabuf_fd).
 * Lifetime: struct kms and its bookkeeping live in the arena given to
 * kms_open; libdrm and libgbm allocate their own objects, freed with their
 * drmModeFree* / gbm_*_destroy calls before kms_open returns or in kms_close.
 * The buffers' maps are valid until kms_close.
 */
#ifndef FAUST_KMS_H
#define FAUST_KMS_H

#include "arena.h"

#include <stddef.h>
#include <stdint.h>

#define KMS_BUFFERS_MAX 3
/* kms_present's and kms_check_display's answer while the display is gone
 * (unplugged, CRTC taken away). Not an exit code: the caller keeps going
 * and calls kms_check_display now and then; kms_present sets the mode again
 * once it returns 0. */
#define KMS_DISPLAY_LOST 64

struct kms_options {
	const char *card;      /* "/dev/dri/card1" or "card1"; NULL: first card with a connected display */
	const char *connector; /* "HDMI-A-1"; NULL or "auto": first connected */
	const char *mode;      /* "1024x768", "1024x768@60"; NULL or "preferred" */
	uint32_t buffers;      /* 2 or 3 */
};

struct kms_buffer {
	void *map;           /* CPU writes go here: height rows of stride bytes */
	uint32_t stride, width, height;
	uint32_t drm_format; /* DRM_FORMAT_XRGB8888 */
	int dmabuf_fd;       /* PRIME export; -1 if none */
};

struct kms;

/* Returns 0, FAUST_EXIT_DISPLAY (no device, no display, not master, no
 * buffers: one line saying which and "use --present headless") or
 * FAUST_EXIT_USAGE (bad mode text, bad buffer count). */
int kms_open(arena *a, const struct kms_options *o, struct kms **out);
/* "card0 HDMI-A-1 1024x768@60 dumb x2 prime atomic" */
void kms_describe(const struct kms *k, char *buf, size_t cap);
uint32_t kms_buffer_count(const struct kms *k);
const struct kms_buffer *kms_get_buffer(const struct kms *k, uint32_t i);
/* A buffer that is neither on screen nor waiting to be: write the next frame
 * there. With 2 buffers it waits for a queued flip to land first. */
uint32_t kms_next_buffer(struct kms *k);
/* Shows buffer i. Returns 0, KMS_DISPLAY_LOST (logged once per loss) or
 * FAUST_EXIT_DISPLAY (a flip event did not come within 1 s). */
int kms_present(struct kms *k, uint32_t i);
/* Waits for a queued flip to land (before a screenshot, or exit).
 * Returns 0 or FAUST_EXIT_DISPLAY (no event within 1 s). */
int kms_wait(struct kms *k);
/* Probes the connector again: 0 if connected (the next kms_present sets
 * the mode again if it had been lost), else KMS_DISPLAY_LOST. */
int kms_check_display(struct kms *k);
/* Frames flipped so far (flip events received, plus the modeset). */
uint64_t kms_frames_shown(const struct kms *k);
void kms_close(struct kms *k);

#endif
