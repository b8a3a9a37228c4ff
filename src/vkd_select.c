/* vkd_select.c: the VK_KHR_display selection rules over plain tables (see
 * vkd_select.h). */
#include "vkd_select.h"

#include "err.h"
#include "kms_select.h"

#include <stdio.h>
#include <string.h>

static bool
is_auto(const char *s)
{
	return s == NULL || s[0] == '\0' || strcmp(s, "auto") == 0;
}

/* part of a connector name: "HDMI-A-1" is one word */
static bool
name_char(char c)
{
	return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '-';
}

bool
vkd_name_matches(const char *display_name, const char *name)
{
	if (display_name == NULL || name == NULL || name[0] == '\0')
		return false;
	if (strcmp(display_name, name) == 0)
		return true;
	size_t n = strlen(name);
	for (const char *s = strstr(display_name, name); s; s = strstr(s + 1, name)) {
		bool left = s == display_name || !name_char(s[-1]);
		if (left && !name_char(s[n]))
			return true;
	}
	return false;
}

uint32_t
vkd_find_display(const struct vkd_tables *t, const char *connector)
{
	for (uint32_t i = 0; i < t->display_count; i++) {
		const struct vkd_display_info *d = &t->displays[i];
		if (is_auto(connector) ? d->mode_count > 0 : vkd_name_matches(d->name, connector))
			return i;
	}
	return VKD_NONE;
}

static uint64_t
area(const struct vkd_mode_info *m)
{
	return (uint64_t)m->width * m->height;
}

static uint32_t
pick_preferred(const struct vkd_display_info *d)
{
	uint32_t native = VKD_NONE, largest = VKD_NONE;
	for (uint32_t i = 0; i < d->mode_count; i++) {
		const struct vkd_mode_info *m = &d->modes[i];
		if (m->width == d->phys_width && m->height == d->phys_height &&
		    (native == VKD_NONE || m->refresh_mhz > d->modes[native].refresh_mhz))
			native = i;
		if (largest == VKD_NONE || area(m) > area(&d->modes[largest]) ||
		    (area(m) == area(&d->modes[largest]) && m->refresh_mhz > d->modes[largest].refresh_mhz))
			largest = i;
	}
	return native != VKD_NONE ? native : largest;
}

static uint32_t
distance(uint32_t a, uint64_t b)
{
	uint64_t d = a > b ? a - b : b - a;
	return d > UINT32_MAX ? UINT32_MAX : (uint32_t)d;
}

static uint32_t
pick_mode(const struct vkd_display_info *d, uint32_t w, uint32_t h, uint32_t hz)
{
	if (w == 0)
		return pick_preferred(d);
	uint32_t best = VKD_NONE;
	for (uint32_t i = 0; i < d->mode_count; i++) {
		const struct vkd_mode_info *m = &d->modes[i];
		if (m->width != w || m->height != h)
			continue;
		if (best == VKD_NONE) {
			best = i;
			continue;
		}
		const struct vkd_mode_info *b = &d->modes[best];
		if (hz != 0 ? distance(m->refresh_mhz, (uint64_t)hz * 1000u) < distance(b->refresh_mhz, (uint64_t)hz * 1000u)
			    : m->refresh_mhz > b->refresh_mhz)
			best = i;
	}
	return best;
}

static void
list_displays(const struct vkd_tables *t, char *buf, size_t cap)
{
	size_t used = 0;
	buf[0] = '\0';
	for (uint32_t i = 0; i < t->display_count; i++)
		kms_list_add(buf, cap, &used, t->displays[i].name ? t->displays[i].name : "(unnamed)");
}

static void
list_modes(const struct vkd_display_info *d, char *buf, size_t cap)
{
	size_t used = 0;
	buf[0] = '\0';
	for (uint32_t i = 0; i < d->mode_count; i++) {
		char m[48];
		snprintf(m, sizeof(m), "%ux%u@%u.%03u", d->modes[i].width, d->modes[i].height,
			 d->modes[i].refresh_mhz / 1000u, d->modes[i].refresh_mhz % 1000u);
		kms_list_add(buf, cap, &used, m);
	}
}

int
vkd_parse_mode(const char *mode, uint32_t *w, uint32_t *h, uint32_t *hz)
{
	*w = *h = *hz = 0;
	if (mode != NULL && mode[0] != '\0' && strcmp(mode, "preferred") != 0 &&
	    (kms_parse_mode(mode, w, h, hz) != 0 || *w == 0 || *h == 0))
		return err_fail(FAUST_EXIT_USAGE, "display mode '%s': expected WxH[@Hz] or 'preferred'", mode);
	return 0;
}

int
vkd_select(const struct vkd_tables *t, const char *device, const char *connector, const char *mode,
	   struct vkd_choice *out)
{
	uint32_t w = 0, h = 0, hz = 0;
	TRY(vkd_parse_mode(mode, &w, &h, &hz));
	uint32_t di = vkd_find_display(t, connector);
	if (di == VKD_NONE && (t->display_count == 0 || is_auto(connector)))
		return err_fail(FAUST_EXIT_DISPLAY, "no display on %s: use --present kms or headless", device);
	if (di == VKD_NONE) {
		char names[256];
		list_displays(t, names, sizeof(names));
		return err_fail(FAUST_EXIT_DISPLAY, "display %s not found on %s (it has: %s)", connector, device,
				names);
	}
	const struct vkd_display_info *d = &t->displays[di];
	const char *dname = d->name ? d->name : "(unnamed)";
	if (d->mode_count == 0)
		return err_fail(FAUST_EXIT_DISPLAY, "display %s on %s offers no modes", dname, device);
	uint32_t mi = pick_mode(d, w, h, hz);
	if (mi == VKD_NONE) {
		char modes[384];
		list_modes(d, modes, sizeof(modes));
		return err_fail(FAUST_EXIT_DISPLAY, "mode %s not offered by %s on %s; it offers %s", mode, dname,
				device, modes);
	}
	out->display = di;
	out->mode = mi;
	return 0;
}

static bool
extent_within(VkExtent2D lo, VkExtent2D hi, uint32_t w, uint32_t h)
{
	return w >= lo.width && h >= lo.height && w <= hi.width && h <= hi.height;
}

/* 2: on this display now, 1: free, 0: on another display */
static uint32_t
plane_rank(const struct vkd_plane_info *p, uint32_t display)
{
	return p->current_display == display ? 2 : p->current_display == VKD_NONE ? 1 : 0;
}

uint32_t
vkd_pick_plane(const struct vkd_plane_info *planes, uint32_t count, uint32_t display, uint32_t w, uint32_t h)
{
	uint32_t best = VKD_NONE;
	if (display >= VKD_DISPLAYS_MAX)
		return best;
	for (uint32_t i = 0; i < count; i++) {
		const struct vkd_plane_info *p = &planes[i];
		if (!(p->displays & (1u << display)) || vkd_pick_alpha(p->alpha) == 0 ||
		    !extent_within(p->min_src, p->max_src, w, h) || !extent_within(p->min_dst, p->max_dst, w, h))
			continue;
		if (best == VKD_NONE || plane_rank(p, display) > plane_rank(&planes[best], display) ||
		    (plane_rank(p, display) == plane_rank(&planes[best], display) &&
		     p->stack_index < planes[best].stack_index))
			best = i;
	}
	return best;
}

VkDisplayPlaneAlphaFlagBitsKHR
vkd_pick_alpha(VkDisplayPlaneAlphaFlagsKHR supported)
{
	static const VkDisplayPlaneAlphaFlagBitsKHR order[] = {
		VK_DISPLAY_PLANE_ALPHA_OPAQUE_BIT_KHR,
		VK_DISPLAY_PLANE_ALPHA_GLOBAL_BIT_KHR,
		VK_DISPLAY_PLANE_ALPHA_PER_PIXEL_BIT_KHR,
		VK_DISPLAY_PLANE_ALPHA_PER_PIXEL_PREMULTIPLIED_BIT_KHR,
	};
	for (size_t i = 0; i < ARRAY_SIZE(order); i++)
		if (supported & order[i])
			return order[i];
	return (VkDisplayPlaneAlphaFlagBitsKHR)0;
}

uint32_t
vkd_pick_format(const VkSurfaceFormatKHR *formats, uint32_t count, bool *swap_rb)
{
	static const struct {
		VkFormat format;
		bool swap_rb;
	} order[] = {
		{VK_FORMAT_B8G8R8A8_UNORM, false},       {VK_FORMAT_B8G8R8A8_SRGB, false},
		{VK_FORMAT_R8G8B8A8_UNORM, true},        {VK_FORMAT_A8B8G8R8_UNORM_PACK32, true},
		{VK_FORMAT_R8G8B8A8_SRGB, true},         {VK_FORMAT_A8B8G8R8_SRGB_PACK32, true},
	};
	for (size_t k = 0; k < ARRAY_SIZE(order); k++)
		for (uint32_t i = 0; i < count; i++)
			if (formats[i].format == order[k].format &&
			    formats[i].colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) {
				*swap_rb = order[k].swap_rb;
				return i;
			}
	return VKD_NONE;
}

uint32_t
vkd_image_count(uint32_t min, uint32_t max, uint32_t cap)
{
	uint32_t n = min > 3 ? min : 3;
	if (max != 0 && n > max)
		n = max;
	if (n > cap)
		n = cap;
	return n < min ? 0 : n;
}

static uint32_t
clamp_u32(uint32_t v, uint32_t lo, uint32_t hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

VkExtent2D
vkd_extent(const VkSurfaceCapabilitiesKHR *caps, uint32_t mode_w, uint32_t mode_h)
{
	if (caps->currentExtent.width != UINT32_MAX)
		return caps->currentExtent;
	VkExtent2D e = {clamp_u32(mode_w, caps->minImageExtent.width, caps->maxImageExtent.width),
			clamp_u32(mode_h, caps->minImageExtent.height, caps->maxImageExtent.height)};
	return e;
}
