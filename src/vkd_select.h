/* vkd_select.h: choose display, mode, plane, surface format, image count and
 * extent for VK_KHR_display.
 *
 * Pure functions over plain tables that mirror what the driver returns
 * (VkDisplayPropertiesKHR, VkDisplayModePropertiesKHR,
 * VkDisplayPlanePropertiesKHR with vkGetDisplayPlaneSupportedDisplaysKHR and
 * VkDisplayPlaneCapabilitiesKHR, VkSurfaceFormatKHR), so the rules are
 * unit-tested against fake tables (tests/unit/test_vkd_select.c) and
 * vkd.c only copies the driver's answers in.
 *
 * Rules:
 *   display  the one whose displayName is the --connector name, or holds it
 *            as a whole word ("DP-1" in "DELL U2415 (DP-1)", not in
 *            "eDP-1"); else the first display that has a mode
 *   mode     preferred: the highest refresh at the display's
 *            physicalResolution, else the largest mode (then the highest
 *            refresh); WxH: the highest refresh of that size; WxH@Hz: the
 *            closest refresh (refresh rates are in millihertz, as Vulkan's)
 *   plane    one that can show the display and whose capabilities for the
 *            mode take its whole size and an alpha mode we can use; the plane
 *            on that display now first, then a free one, then any; the lowest
 *            stack index among equals
 *   alpha    opaque, else global (1.0), else per-pixel (faust writes alpha 1)
 *   format   B8G8R8A8 (the XRGB8888 words present.comp writes), else R8G8B8A8
 *            or A8B8G8R8 with red and blue swapped; UNORM before SRGB (the
 *            bytes are sRGB already and are copied, not converted); only the
 *            sRGB non-linear colour space
 *   images   3, within the surface's [min, max]
 *   extent   the surface's currentExtent, else the mode's size within
 *            [minImageExtent, maxImageExtent]
 * Indices use VKD_NONE (UINT32_MAX) for "none".
 * Does not: call Vulkan, allocate, or keep pointers past a call.
 */
#ifndef FAUST_VKD_SELECT_H
#define FAUST_VKD_SELECT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <vulkan/vulkan.h>

#define VKD_NONE UINT32_MAX
#define VKD_DISPLAYS_MAX 32 /* vkd_plane_info.displays is a bit mask */

struct vkd_mode_info {
	uint32_t width, height; /* visibleRegion */
	uint32_t refresh_mhz;   /* refreshRate */
};

struct vkd_display_info {
	const char *name;                  /* displayName; may be NULL */
	uint32_t phys_width, phys_height;  /* physicalResolution */
	const struct vkd_mode_info *modes;
	uint32_t mode_count;
};

struct vkd_plane_info {
	uint32_t displays;        /* bit i: can show displays[i] (SupportedDisplays) */
	uint32_t current_display; /* index of currentDisplay; VKD_NONE: not attached */
	uint32_t stack_index;     /* currentStackIndex */
	/* VkDisplayPlaneCapabilitiesKHR for the chosen mode (zero where unknown) */
	VkDisplayPlaneAlphaFlagsKHR alpha;
	VkExtent2D min_src, max_src, min_dst, max_dst;
};

struct vkd_tables {
	const struct vkd_display_info *displays;
	uint32_t display_count;
};

struct vkd_choice {
	uint32_t display; /* into displays */
	uint32_t mode;    /* into displays[display].modes */
};

/* Does name (a --connector value) pick the display called display_name? */
bool vkd_name_matches(const char *display_name, const char *name);

/* --display-mode: NULL/""/"preferred" (w = 0), "WxH" or "WxH@Hz" (hz 0 if
 * not given). Returns 0, or prints one line and returns FAUST_EXIT_USAGE. */
int vkd_parse_mode(const char *mode, uint32_t *w, uint32_t *h, uint32_t *hz);

/* Display and mode. device names the Vulkan device in messages. connector,
 * mode: NULL or "auto"/"preferred" for the defaults. Returns 0, or prints one
 * line (err_fail) and returns FAUST_EXIT_DISPLAY (no display, the named one
 * absent, no modes, mode not offered: the message lists what is) or
 * FAUST_EXIT_USAGE (mode not WxH[@Hz]). */
int vkd_select(const struct vkd_tables *t, const char *device, const char *connector, const char *mode,
	       struct vkd_choice *out);

/* The display the connector names (NULL/"auto": the first with a mode;
 * what --present auto asks for); VKD_NONE if none. */
uint32_t vkd_find_display(const struct vkd_tables *t, const char *connector);

/* The plane for display index `display` showing a w x h mode; VKD_NONE if none. */
uint32_t vkd_pick_plane(const struct vkd_plane_info *planes, uint32_t count, uint32_t display, uint32_t w,
			uint32_t h);

/* One alpha mode bit out of a plane's supportedAlpha; 0 if none is usable. */
VkDisplayPlaneAlphaFlagBitsKHR vkd_pick_alpha(VkDisplayPlaneAlphaFlagsKHR supported);

/* Index into formats (VKD_NONE if none fits); *swap_rb: the shader must
 * write red in the low byte. */
uint32_t vkd_pick_format(const VkSurfaceFormatKHR *formats, uint32_t count, bool *swap_rb);

/* Swapchain images: 3 within [min, max] (max 0: no limit), and at most
 * cap; 0 if min is above cap. */
uint32_t vkd_image_count(uint32_t min, uint32_t max, uint32_t cap);

/* The swapchain extent for a surface with these capabilities showing a
 * mode_w x mode_h mode. */
VkExtent2D vkd_extent(const VkSurfaceCapabilitiesKHR *caps, uint32_t mode_w, uint32_t mode_h);

#endif
