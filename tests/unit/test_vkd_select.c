/* test_vkd_select.c: VK_KHR_display display, mode, plane, alpha, format,
 * image count and extent choice against fake driver-shaped tables, and the
 * exact messages of each failure. */
#include "err.h"
#include "support.h"
#include "vkd_select.h"

#include <stdio.h>
#include <string.h>

static char msg[512];

static int
sel(const struct vkd_tables *t, const char *conn, const char *mode, struct vkd_choice *c)
{
	test_capture_begin();
	c->display = c->mode = VKD_NONE;
	int st = vkd_select(t, "radv TEST", conn, mode, c);
	snprintf(msg, sizeof(msg), "%s", test_capture_end());
	return st;
}

/* Three displays as radv and NVIDIA name them: a laptop panel with no
 * modes (lid closed), a monitor whose native 2560x1440 is not listed first,
 * and an HDMI TV. Refresh rates in millihertz. */
static const struct vkd_mode_info dell_modes[] = {
	{1920, 1080, 60000}, {2560, 1440, 59951}, {2560, 1440, 143912}, {1280, 720, 60000},
	{1920, 1080, 50000}, {1920, 1080, 74973},
};
static const struct vkd_mode_info tv_modes[] = {{1280, 720, 60000}, {1920, 1080, 30000}, {1920, 1080, 24000}};
static const struct vkd_display_info displays[] = {
	{"eDP-1", 1920, 1080, NULL, 0},
	{"DELL S2721DGF (DP-1)", 2560, 1440, dell_modes, ARRAY_SIZE(dell_modes)},
	{"HDMI-A-1", 0, 0, tv_modes, ARRAY_SIZE(tv_modes)},
};
static const struct vkd_tables board = {displays, ARRAY_SIZE(displays)};

TEST(names)
{
	CHECK(vkd_name_matches("HDMI-A-1", "HDMI-A-1"), "exact");
	CHECK(vkd_name_matches("DELL S2721DGF (DP-1)", "DP-1"), "a whole word in NVIDIA's name");
	CHECK(!vkd_name_matches("eDP-1", "DP-1"), "DP-1 is not eDP-1");
	CHECK(!vkd_name_matches("DELL (DP-10)", "DP-1"), "DP-1 is not DP-10");
	CHECK(!vkd_name_matches("HDMI-A-1", "HDMI-A"), "a prefix is not the name");
	CHECK(vkd_name_matches("DP-1 DP-10", "DP-10"), "the second occurrence counts");
	CHECK(!vkd_name_matches(NULL, "DP-1"), "unnamed display");
	CHECK(!vkd_name_matches("DP-1", ""), "empty name");
}

TEST(auto_skips_displays_without_modes)
{
	struct vkd_choice c;
	CHECK(sel(&board, NULL, NULL, &c) == 0, "%s", msg);
	CHECK(c.display == 1, "display %u, want 1 (eDP-1 has no modes)", c.display);
	/* preferred: the native 2560x1440, its highest refresh, not the first listed */
	CHECK(c.mode == 2, "mode %u, want 2 (2560x1440@143.912)", c.mode);
	CHECK(sel(&board, "auto", "preferred", &c) == 0 && c.display == 1 && c.mode == 2, "%s", msg);
	CHECK(vkd_find_display(&board, NULL) == 1, "find auto");
	CHECK(vkd_find_display(&board, "eDP-1") == 0, "find by name whatever its modes");
	CHECK(vkd_find_display(&board, "DP-2") == VKD_NONE, "find absent");
}

TEST(preferred_without_physical_resolution)
{
	/* the TV reports no physical size: the largest mode, then the highest refresh */
	struct vkd_choice c;
	CHECK(sel(&board, "HDMI-A-1", NULL, &c) == 0, "%s", msg);
	CHECK(c.display == 2 && c.mode == 1, "display %u mode %u, want 2/1 (1920x1080@30)", c.display, c.mode);
}

TEST(modes)
{
	struct vkd_choice c;
	CHECK(sel(&board, "DP-1", "1920x1080", &c) == 0 && c.mode == 5, "WxH: highest refresh (74.973), mode %u %s",
	      c.mode, msg);
	CHECK(sel(&board, "DP-1", "1920x1080@50", &c) == 0 && c.mode == 4, "@50: mode %u", c.mode);
	CHECK(sel(&board, "DP-1", "1920x1080@70", &c) == 0 && c.mode == 5,
	      "@70: 74.973 is 4.973 Hz away, 60 is 10: mode %u", c.mode);
	CHECK(sel(&board, "DP-1", "1920x1080@67", &c) == 0 && c.mode == 0,
	      "@67: 60 is 7 Hz away, 74.973 is 7.973: mode %u", c.mode);
	CHECK(sel(&board, "DP-1", "2560x1440@60", &c) == 0 && c.mode == 1, "@60: 59.951, mode %u", c.mode);
	CHECK(sel(&board, "DP-1", "2560x1440@144", &c) == 0 && c.mode == 2, "@144: 143.912, mode %u", c.mode);
	CHECK(sel(&board, "DP-1", "1280x720@1000", &c) == 0 && c.mode == 3, "the only 1280x720, mode %u", c.mode);
}

TEST(errors)
{
	struct vkd_choice c;
	CHECK(sel(&board, NULL, "big", &c) == FAUST_EXIT_USAGE, "bad mode text");
	CHECK(strcmp(msg, "faust: display mode 'big': expected WxH[@Hz] or 'preferred'") == 0, "%s", msg);
	CHECK(sel(&board, NULL, "0x480", &c) == FAUST_EXIT_USAGE, "zero width");
	uint32_t w, h, hz;
	test_capture_begin();
	int st = vkd_parse_mode("1920x1080@", &w, &h, &hz);
	test_capture_end();
	CHECK(st == FAUST_EXIT_USAGE, "trailing @");
	CHECK(vkd_parse_mode("1920x1080@75", &w, &h, &hz) == 0 && w == 1920 && h == 1080 && hz == 75, "%ux%u@%u", w,
	      h, hz);
	CHECK(vkd_parse_mode("preferred", &w, &h, &hz) == 0 && w == 0, "preferred: w 0");
	CHECK(sel(&board, "DP-2", NULL, &c) == FAUST_EXIT_DISPLAY, "absent display");
	CHECK(strcmp(msg, "faust: display DP-2 not found on radv TEST (it has: eDP-1, DELL S2721DGF (DP-1), "
			  "HDMI-A-1)") == 0,
	      "%s", msg);
	CHECK(sel(&board, "eDP-1", NULL, &c) == FAUST_EXIT_DISPLAY, "no modes");
	CHECK(strcmp(msg, "faust: display eDP-1 on radv TEST offers no modes") == 0, "%s", msg);
	CHECK(sel(&board, "HDMI-A-1", "800x600", &c) == FAUST_EXIT_DISPLAY, "mode not offered");
	CHECK(strcmp(msg, "faust: mode 800x600 not offered by HDMI-A-1 on radv TEST; it offers 1280x720@60.000, "
			  "1920x1080@30.000, 1920x1080@24.000") == 0,
	      "%s", msg);
	CHECK(c.display == VKD_NONE && c.mode == VKD_NONE, "no choice written on failure");
}

TEST(no_display)
{
	struct vkd_choice c;
	struct vkd_tables none = {NULL, 0};
	CHECK(sel(&none, NULL, NULL, &c) == FAUST_EXIT_DISPLAY, "zero displays");
	CHECK(strcmp(msg, "faust: no display on radv TEST: use --present kms or headless") == 0, "%s", msg);
	CHECK(sel(&none, "HDMI-A-1", NULL, &c) == FAUST_EXIT_DISPLAY, "zero displays, named");
	CHECK(strcmp(msg, "faust: no display on radv TEST: use --present kms or headless") == 0, "%s", msg);
	/* displays listed, none with a mode: auto says the same */
	struct vkd_tables modeless = {displays, 1};
	CHECK(sel(&modeless, NULL, NULL, &c) == FAUST_EXIT_DISPLAY, "modeless");
	CHECK(strcmp(msg, "faust: no display on radv TEST: use --present kms or headless") == 0, "%s", msg);
	CHECK(vkd_find_display(&modeless, NULL) == VKD_NONE, "auto finds none");
}

#define OPQ VK_DISPLAY_PLANE_ALPHA_OPAQUE_BIT_KHR
#define BIG {0, 0}, {8192, 8192}, {0, 0}, {8192, 8192}

TEST(planes)
{
	/* display 1 at 2560x1440 */
	struct vkd_plane_info p[] = {
		{0x1, VKD_NONE, 0, OPQ, BIG},                              /* eDP only */
		{0x6, 0, 1, OPQ, BIG},                                     /* on eDP now */
		{0x2, VKD_NONE, 3, OPQ, BIG},                              /* free */
		{0x2, VKD_NONE, 2, OPQ, BIG},                              /* free, lower stack */
		{0x2, VKD_NONE, 0, OPQ, {0, 0}, {1920, 1080}, {0, 0}, {1920, 1080}}, /* too small */
		{0x2, VKD_NONE, 0, 0, BIG},                                /* no alpha mode */
	};
	uint32_t k = vkd_pick_plane(p, ARRAY_SIZE(p), 1, 2560, 1440);
	CHECK(k == 3, "plane %u, want 3 (free, stack 2; 4 is too small, 5 has no alpha)", k);
	CHECK(vkd_pick_plane(p, ARRAY_SIZE(p), 1, 1920, 1080) == 4, "1080p fits plane 4 (stack 0)");
	p[2].current_display = 1;
	k = vkd_pick_plane(p, ARRAY_SIZE(p), 1, 2560, 1440);
	CHECK(k == 2, "plane %u, want 2 (on this display now)", k);
	p[2].current_display = VKD_NONE;
	p[2].displays = p[3].displays = 0;
	k = vkd_pick_plane(p, ARRAY_SIZE(p), 1, 2560, 1440);
	CHECK(k == 1, "plane %u, want 1 (taken from eDP as the last resort)", k);
	CHECK(vkd_pick_plane(p, ARRAY_SIZE(p), 2, 1280, 720) == 1, "display 2 by plane 1's mask 0x6");
	CHECK(vkd_pick_plane(p, ARRAY_SIZE(p), 3, 1280, 720) == VKD_NONE, "no plane for display 3");
	struct vkd_plane_info minimum = {0x1, VKD_NONE, 0, OPQ, {1024, 768}, {8192, 8192}, {0, 0}, {8192, 8192}};
	CHECK(vkd_pick_plane(&minimum, 1, 0, 800, 600) == VKD_NONE, "below minSrcExtent");
	CHECK(vkd_pick_plane(&minimum, 1, 40, 1024, 768) == VKD_NONE, "display index past the mask");
}

TEST(alpha)
{
	CHECK(vkd_pick_alpha(VK_DISPLAY_PLANE_ALPHA_OPAQUE_BIT_KHR | VK_DISPLAY_PLANE_ALPHA_GLOBAL_BIT_KHR) ==
		      VK_DISPLAY_PLANE_ALPHA_OPAQUE_BIT_KHR,
	      "opaque first");
	CHECK(vkd_pick_alpha(VK_DISPLAY_PLANE_ALPHA_GLOBAL_BIT_KHR | VK_DISPLAY_PLANE_ALPHA_PER_PIXEL_BIT_KHR) ==
		      VK_DISPLAY_PLANE_ALPHA_GLOBAL_BIT_KHR,
	      "global before per-pixel");
	CHECK(vkd_pick_alpha(VK_DISPLAY_PLANE_ALPHA_PER_PIXEL_PREMULTIPLIED_BIT_KHR) ==
		      VK_DISPLAY_PLANE_ALPHA_PER_PIXEL_PREMULTIPLIED_BIT_KHR,
	      "premultiplied as the last one");
	CHECK(vkd_pick_alpha(0) == 0, "none");
}

TEST(formats)
{
	bool swap = true;
	const VkSurfaceFormatKHR a[] = {
		{VK_FORMAT_A2B10G10R10_UNORM_PACK32, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR},
		{VK_FORMAT_B8G8R8A8_SRGB, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR},
		{VK_FORMAT_B8G8R8A8_UNORM, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR},
	};
	CHECK(vkd_pick_format(a, 3, &swap) == 2 && !swap, "B8G8R8A8_UNORM: XRGB8888 words as they are");
	CHECK(vkd_pick_format(a, 2, &swap) == 1 && !swap, "B8G8R8A8_SRGB: the same bytes");
	const VkSurfaceFormatKHR b[] = {
		{VK_FORMAT_B8G8R8A8_UNORM, VK_COLOR_SPACE_DISPLAY_P3_NONLINEAR_EXT},
		{VK_FORMAT_A8B8G8R8_UNORM_PACK32, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR},
		{VK_FORMAT_R8G8B8A8_UNORM, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR},
	};
	swap = false;
	CHECK(vkd_pick_format(b, 3, &swap) == 2 && swap, "R8G8B8A8_UNORM, red in the low byte (P3 skipped)");
	CHECK(vkd_pick_format(b, 2, &swap) == 1 && swap, "A8B8G8R8 has R8G8B8A8's byte order");
	CHECK(vkd_pick_format(a, 1, &swap) == VKD_NONE, "10-bit only: none");
	CHECK(vkd_pick_format(NULL, 0, &swap) == VKD_NONE, "no formats");
}

TEST(image_count)
{
	CHECK(vkd_image_count(2, 0, 8) == 3, "3 where the surface allows it");
	CHECK(vkd_image_count(1, 2, 8) == 2, "max 2");
	CHECK(vkd_image_count(4, 0, 8) == 4, "min 4 is the floor");
	CHECK(vkd_image_count(2, 3, 2) == 2, "cap below 3");
	CHECK(vkd_image_count(9, 0, 8) == 0, "min above the cap: none");
}

TEST(extent)
{
	VkSurfaceCapabilitiesKHR c;
	memset(&c, 0, sizeof(c));
	c.currentExtent = (VkExtent2D){1920, 1080};
	VkExtent2D e = vkd_extent(&c, 2560, 1440);
	CHECK(e.width == 1920 && e.height == 1080, "currentExtent wins: %ux%u", e.width, e.height);
	c.currentExtent = (VkExtent2D){UINT32_MAX, UINT32_MAX};
	c.minImageExtent = (VkExtent2D){1, 1};
	c.maxImageExtent = (VkExtent2D){2048, 2048};
	e = vkd_extent(&c, 2560, 1440);
	CHECK(e.width == 2048 && e.height == 1440, "mode clamped to maxImageExtent: %ux%u", e.width, e.height);
}

int
main(void)
{
	RUN(names);
	RUN(auto_skips_displays_without_modes);
	RUN(preferred_without_physical_resolution);
	RUN(modes);
	RUN(errors);
	RUN(no_display);
	RUN(planes);
	RUN(alpha);
	RUN(formats);
	RUN(image_count);
	RUN(extent);
	return test_summary("test_vkd_select");
}
