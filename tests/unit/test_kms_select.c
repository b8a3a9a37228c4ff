/* test_kms_select.c: connector, mode, CRTC and plane selection against fake
 * libdrm-shaped tables, and the exact messages of each failure. */
#include "err.h"
#include "kms_select.h"
#include "support.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

enum { VGA = 1, DP = 10, HDMI_A = 11, VIRTUAL = 15 };

static char msg[512];

/* kms_select with stderr captured into msg (newline dropped) */
static int
sel(const struct kms_tables *t, const char *conn, const char *mode, struct kms_choice *c)
{
	test_capture_begin();
	c->connector = c->mode = c->encoder = c->crtc = c->plane = KMS_NONE;
	int st = kms_select(t, "card0", conn, mode, c);
	snprintf(msg, sizeof(msg), "%s", test_capture_end());
	return st;
}

/* A board with two CRTCs (ids 40, 41), three connectors:
 * VGA-1 disconnected, HDMI-A-1 connected, DP-1 connected. */
static const uint32_t crtcs[] = {40, 41};
static const struct kms_mode_info hdmi_modes[] = {
	{1920, 1080, 60, 1}, {1920, 1080, 50, 0}, {1280, 720, 60, 0},
	{1280, 720, 50, 0},  {1024, 768, 75, 0},  {1024, 768, 60, 0},
};
static const struct kms_mode_info dp_modes[] = {{800, 600, 60, 0}, {640, 480, 60, 0}};
static const uint32_t vga_enc[] = {30};
static const uint32_t hdmi_enc[] = {31};
static const uint32_t dp_enc[] = {32, 33};
static struct kms_connector_info conns[] = {
	{50, VGA, 1, KMS_DISCONNECTED, 0, NULL, 0, vga_enc, 1},
	{51, HDMI_A, 1, KMS_CONNECTED, 0, hdmi_modes, ARRAY_SIZE(hdmi_modes), hdmi_enc, 1},
	{52, DP, 1, KMS_CONNECTED, 0, dp_modes, ARRAY_SIZE(dp_modes), dp_enc, 2},
};
static struct kms_encoder_info encs[] = {
	{30, 0, 0x1},
	{31, 0, 0x3},
	{32, 0, 0x0}, /* reaches no CRTC: the next encoder must be used */
	{33, 0, 0x2},
};
static struct kms_plane_info planes[] = {
	{60, KMS_PLANE_OVERLAY, 0x3, 0},
	{61, KMS_PLANE_PRIMARY, 0x1, 0},
	{62, KMS_PLANE_CURSOR, 0x3, 0},
	{63, KMS_PLANE_PRIMARY, 0x2, 0},
	{64, KMS_PLANE_PRIMARY, 0x2, 0},
};

static struct kms_tables
board(void)
{
	struct kms_tables t = {crtcs, ARRAY_SIZE(crtcs), conns, ARRAY_SIZE(conns),
			       encs, ARRAY_SIZE(encs), planes, ARRAY_SIZE(planes)};
	return t;
}

TEST(connector_names)
{
	char n[32];
	kms_connector_name(HDMI_A, 1, n, sizeof(n));
	CHECK(strcmp(n, "HDMI-A-1") == 0, "%s", n);
	kms_connector_name(VIRTUAL, 2, n, sizeof(n));
	CHECK(strcmp(n, "Virtual-2") == 0, "%s", n);
	kms_connector_name(14, 1, n, sizeof(n));
	CHECK(strcmp(n, "eDP-1") == 0, "%s", n);
	kms_connector_name(99, 3, n, sizeof(n));
	CHECK(strcmp(n, "Unknown-3") == 0, "%s", n);
}

TEST(auto_picks_first_connected)
{
	struct kms_tables t = board();
	struct kms_choice c;
	CHECK(sel(&t, NULL, NULL, &c) == 0, "%s", msg);
	CHECK(c.connector == 1, "connector %u, want 1 (HDMI-A-1; VGA-1 is disconnected)", c.connector);
	CHECK(c.mode == 0, "mode %u, want the preferred 0", c.mode);
	CHECK(c.encoder == 1 && c.crtc == 0, "encoder %u crtc %u", c.encoder, c.crtc);
	CHECK(c.plane == 1, "plane %u, want 1 (the primary for CRTC 0)", c.plane);
	CHECK(sel(&t, "auto", "preferred", &c) == 0 && c.connector == 1 && c.mode == 0, "%s", msg);
	CHECK(kms_find_connector(&t, "VGA-1") == 0, "find VGA-1 whatever its state");
	CHECK(kms_find_connector(&t, "HDMI-A-2") == KMS_NONE, "find absent");
}

TEST(named_connector_and_encoder_fallback)
{
	struct kms_tables t = board();
	struct kms_choice c;
	CHECK(sel(&t, "DP-1", NULL, &c) == 0, "%s", msg);
	CHECK(c.connector == 2, "connector %u", c.connector);
	/* no preferred flag: the first listed mode */
	CHECK(c.mode == 0, "mode %u", c.mode);
	/* encoder 32 reaches nothing; 33 reaches CRTC 1 only */
	CHECK(c.encoder == 3 && c.crtc == 1, "encoder %u crtc %u", c.encoder, c.crtc);
	CHECK(c.plane == 3, "plane %u, want the first primary for CRTC 1", c.plane);
}

TEST(prefers_current_route)
{
	struct kms_tables t = board();
	struct kms_choice c;
	conns[1].encoder_id = 31;
	encs[1].crtc_id = 41; /* HDMI runs on CRTC 41 (index 1) now */
	planes[4].crtc_id = 41;
	int st = sel(&t, "HDMI-A-1", NULL, &c);
	conns[1].encoder_id = 0;
	encs[1].crtc_id = 0;
	planes[4].crtc_id = 0;
	CHECK(st == 0, "%s", msg);
	CHECK(c.crtc == 1, "crtc %u, want the current one (1)", c.crtc);
	CHECK(c.plane == 4, "plane %u, want the primary on that CRTC now (4)", c.plane);
}

TEST(modes)
{
	struct kms_tables t = board();
	struct kms_choice c;
	CHECK(sel(&t, NULL, "1280x720", &c) == 0 && c.mode == 2, "WxH: highest refresh, mode %u %s",
	      c.mode, msg);
	CHECK(sel(&t, NULL, "1920x1080", &c) == 0 && c.mode == 0, "WxH: preferred first, mode %u",
	      c.mode);
	CHECK(sel(&t, NULL, "1920x1080@49", &c) == 0 && c.mode == 1, "@49: closest is 50, mode %u",
	      c.mode);
	CHECK(sel(&t, NULL, "1024x768@70", &c) == 0 && c.mode == 4, "@70: 75 is closer than 60, mode %u",
	      c.mode);
	CHECK(sel(&t, NULL, "1024x768@67", &c) == 0 && c.mode == 5, "@67: 60 is closer, mode %u",
	      c.mode);
	CHECK(sel(&t, NULL, "1024x768@200", &c) == 0 && c.mode == 4, "@200: closest 75, mode %u",
	      c.mode);
}

TEST(errors)
{
	struct kms_tables t = board();
	struct kms_choice c;
	CHECK(sel(&t, NULL, "800x600", &c) == FAUST_EXIT_DISPLAY, "mode not offered");
	CHECK(strcmp(msg, "faust: mode 800x600 not offered by HDMI-A-1 on card0; it offers "
			  "1920x1080@60 (preferred), 1920x1080@50, 1280x720@60, 1280x720@50, "
			  "1024x768@75, 1024x768@60") == 0,
	      "got '%s'", msg);
	CHECK(c.connector == KMS_NONE, "no choice written on failure");

	CHECK(sel(&t, "HDMI-A-2", NULL, &c) == FAUST_EXIT_DISPLAY, "absent");
	CHECK(strcmp(msg, "faust: connector HDMI-A-2 not found on card0 (it has: VGA-1, HDMI-A-1, DP-1)") == 0,
	      "got '%s'", msg);

	CHECK(sel(&t, "VGA-1", NULL, &c) == FAUST_EXIT_DISPLAY, "disconnected");
	CHECK(strcmp(msg, "faust: connector VGA-1 on card0 is disconnected; use --present headless") == 0,
	      "got '%s'", msg);

	CHECK(sel(&t, NULL, "big", &c) == FAUST_EXIT_USAGE, "bad mode string");
	CHECK(strcmp(msg, "faust: display mode 'big': expected WxH[@Hz] or 'preferred'") == 0,
	      "got '%s'", msg);
	CHECK(sel(&t, NULL, "1024x768@", &c) == FAUST_EXIT_USAGE, "'@' without Hz: %s", msg);
	CHECK(sel(&t, NULL, "0x768", &c) == FAUST_EXIT_USAGE, "zero width: %s", msg);

	struct kms_tables none = t;
	none.connector_count = 1; /* only the disconnected VGA-1 */
	CHECK(sel(&none, NULL, NULL, &c) == FAUST_EXIT_DISPLAY, "none connected");
	CHECK(strcmp(msg, "faust: no connected display on card0 (1 connectors); use --present headless") == 0,
	      "got '%s'", msg);

	conns[1].mode_count = 0;
	int st = sel(&t, NULL, NULL, &c);
	conns[1].mode_count = ARRAY_SIZE(hdmi_modes);
	CHECK(st == FAUST_EXIT_DISPLAY && strcmp(msg, "faust: connector HDMI-A-1 on card0 offers no modes") == 0,
	      "no modes: %d '%s'", st, msg);

	encs[1].possible_crtcs = 0;
	st = sel(&t, NULL, NULL, &c);
	encs[1].possible_crtcs = 0x3;
	CHECK(st == FAUST_EXIT_DISPLAY && strcmp(msg, "faust: no CRTC can drive HDMI-A-1 on card0") == 0,
	      "no crtc: %d '%s'", st, msg);
}

/* the lists in the messages are cut at their last whole entry, then ", ..." */
TEST(list_cut_at_whole_entry)
{
	char buf[24];
	size_t used = 0;
	buf[0] = '\0';
	const char *items[] = {"VGA-1", "HDMI-A-1", "DisplayPort-1", "DP-1"};
	for (size_t i = 0; i < ARRAY_SIZE(items); i++)
		kms_list_add(buf, sizeof(buf), &used, items[i]);
	CHECK(strcmp(buf, "VGA-1, HDMI-A-1, ...") == 0, "got '%s'", buf);
	char small[8];
	used = 0;
	kms_list_add(small, sizeof(small), &used, "1920x1080@60");
	CHECK(strcmp(small, "...") == 0, "first entry too long: '%s'", small);
	char tight[18]; /* "VGA-1, HDMI-A-1" and no room left for ", ..." */
	used = 0;
	for (size_t i = 0; i < ARRAY_SIZE(items); i++)
		kms_list_add(tight, sizeof(tight), &used, items[i]);
	CHECK(strcmp(tight, "VGA-1, HDMI-A-1") == 0, "got '%s'", tight);
}

TEST(no_planes_is_legacy)
{
	struct kms_tables t = board();
	struct kms_choice c;
	t.plane_count = 0;
	CHECK(sel(&t, NULL, NULL, &c) == 0 && c.plane == KMS_NONE, "plane %u, want KMS_NONE", c.plane);
	t = board();
	t.planes = planes + 2; /* cursor and CRTC-1 primaries only: HDMI on CRTC 0 has none */
	t.plane_count = 1;
	CHECK(sel(&t, NULL, NULL, &c) == 0 && c.plane == KMS_NONE, "cursor is not primary: %u", c.plane);
}

int
main(void)
{
	RUN(connector_names);
	RUN(auto_picks_first_connected);
	RUN(named_connector_and_encoder_fallback);
	RUN(prefers_current_route);
	RUN(modes);
	RUN(errors);
	RUN(list_cut_at_whole_entry);
	RUN(no_planes_is_legacy);
	return test_summary("test_kms_select");
}
