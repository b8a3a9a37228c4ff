/* test_board.c: board.conf parsing: every bad-input class with its exact
 * message, lookup by name and path, and the override rule (set bits). */
#include "board.h"
#include "err.h"
#include "support.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static arena *A;
static char msg[512];

/* Runs board_parse on text with stderr captured into msg (newline dropped). */
static int
parse(const char *text, struct board_profile *p)
{
	test_capture_begin();
	int st = board_parse(A, "t.conf", text, strlen(text), p);
	snprintf(msg, sizeof(msg), "%s", test_capture_end());
	return st;
}

static void
expect_error(const char *text, const char *want, int file_line)
{
	struct board_profile p;
	int st = parse(text, &p);
	if (st != FAUST_EXIT_INPUT)
		test_fail_at(__FILE__, file_line, "status %d, want FAUST_EXIT_INPUT for:\n%s", st,
			     text);
	else if (strcmp(msg, want) != 0)
		test_fail_at(__FILE__, file_line, "message\n      got  '%s'\n      want '%s'", msg,
			     want);
}
#define EXPECT_ERROR(text, want) expect_error(text, want, __LINE__)

TEST(parses_every_key)
{
	struct board_profile p;
	int st = parse("# a comment\n"
		       "\n"
		       "name = tiny-1\n"
		       "size = 64x48   # trailing comment\n"
		       "connector = HDMI-A-1\n"
		       "display_mode = 1024x768@60\n"
		       "present = kms\n"
		       "  spp=4\n"
		       "bounces = 0\n"
		       "mode = temporal\n"
		       "gbuffer = trace\n"
		       "color_alpha = 0.25\n"
		       "moments_alpha = 1\n"
		       "iterations = 4\n"
		       "history_tap = 3\n"
		       "split_lighting = yes\n"
		       "scene = scenes/a#b.scene\n"
		       "arena_mib = 16\n"
		       "device_budget_mib = 256\n"
		       "fps_cap = 30\n"
		       "device = 1\r\n",
		       &p);
	CHECK(st == 0, "status %d: %s", st, msg);
	CHECK(strcmp(p.name, "tiny-1") == 0, "name %s", p.name);
	CHECK(p.width == 64 && p.height == 48, "size %ux%u", p.width, p.height);
	CHECK(strcmp(p.connector, "HDMI-A-1") == 0, "connector %s", p.connector);
	CHECK(p.display_width == 1024 && p.display_height == 768 && p.display_refresh == 60,
	      "display %ux%u@%u", p.display_width, p.display_height, p.display_refresh);
	CHECK(p.present == BOARD_PRESENT_KMS, "present %u", p.present);
	CHECK(p.spp == 4 && p.bounces == 0, "spp %u bounces %u", p.spp, p.bounces);
	CHECK(p.mode == BOARD_MODE_TEMPORAL && p.gbuffer == 1, "mode %u gbuffer %u", p.mode, p.gbuffer);
	CHECK(p.color_alpha == 0.25f && p.moments_alpha == 1.0f, "alphas %g %g",
	      (double)p.color_alpha, (double)p.moments_alpha);
	CHECK(p.iterations == 4 && p.history_tap == 3, "iterations %u tap %u", p.iterations,
	      p.history_tap);
	CHECK(p.split_lighting, "split_lighting = yes not taken");
	/* '#' not after a blank is part of the value */
	CHECK(strcmp(p.scene, "scenes/a#b.scene") == 0, "scene %s", p.scene);
	CHECK(p.arena_mib == 16 && p.device_budget_mib == 256 && p.fps_cap == 30, "mib %u %u %u",
	      p.arena_mib, p.device_budget_mib, p.fps_cap);
	CHECK(strcmp(p.device, "1") == 0, "device '%s'", p.device);
	CHECK(p.set == (1u << BOARD_KEY_COUNT) - 1, "set 0x%x", p.set);
}

TEST(defaults_when_empty)
{
	struct board_profile p;
	CHECK(parse("", &p) == 0, "empty file: %s", msg);
	CHECK(p.set == 0, "set 0x%x", p.set);
	CHECK(!p.split_lighting, "split lighting is off by default");
	CHECK(p.spp == 1 && p.width == 320 && p.height == 240, "defaults %u %ux%u", p.spp, p.width,
	      p.height);
	CHECK(strcmp(p.scene, "builtin:cornell") == 0 && strcmp(p.connector, "auto") == 0,
	      "scene %s connector %s", p.scene, p.connector);
	CHECK(parse("display_mode = preferred\n", &p) == 0 && p.display_width == 0 &&
		      p.display_refresh == 0,
	      "preferred: %s", msg);
	CHECK(parse("display_mode = 800x600\n", &p) == 0 && p.display_refresh == 0,
	      "no refresh: %s", msg);
	CHECK(parse("gbuffer = trace\n", &p) == 0 && p.gbuffer == 1 && (p.set & BOARD_BIT(GBUFFER)),
	      "gbuffer = trace: %s", msg);
}

TEST(syntax_errors)
{
	EXPECT_ERROR("spp = 1\nbogus\n", "t.conf:2: expected 'key = value', got 'bogus'");
	EXPECT_ERROR(" = 3\n", "t.conf:1: expected 'key = value': no key before '='");
	EXPECT_ERROR("\n\nfoo = 1\n", "t.conf:3: unknown key 'foo'");
	EXPECT_ERROR("spp =\n", "t.conf:1: spp: no value");
	EXPECT_ERROR("spp = # only a comment\n", "t.conf:1: spp: no value");
	EXPECT_ERROR("spp = 1\n# x\nspp = 2\n", "t.conf:3: duplicate key 'spp' (first given on line 1)");
	char big[1100];
	memset(big, 'a', sizeof(big) - 1);
	big[sizeof(big) - 1] = '\0';
	EXPECT_ERROR(big, "t.conf:1: line too long (at most 1023 characters)");
	struct board_profile p;
	CHECK(board_parse(A, "t.conf", "spp = 1\n\0x", 10, &p) == FAUST_EXIT_INPUT,
	      "a NUL byte is bad input");
}

TEST(number_errors)
{
	EXPECT_ERROR("spp = 0\n", "t.conf:1: spp: 0 is out of range 1..1024");
	EXPECT_ERROR("spp = 1025\n", "t.conf:1: spp: 1025 is out of range 1..1024");
	EXPECT_ERROR("spp = 99999999999999999999999\n",
		     "t.conf:1: spp: 99999999999999999999999 is out of range 1..1024");
	EXPECT_ERROR("spp = 4x\n", "t.conf:1: spp: expected an integer in 1..1024, got '4x'");
	EXPECT_ERROR("spp = -1\n", "t.conf:1: spp: expected an integer in 1..1024, got '-1'");
	EXPECT_ERROR("bounces = 65\n", "t.conf:1: bounces: 65 is out of range 0..64");
	EXPECT_ERROR("iterations = 11\n", "t.conf:1: iterations: 11 is out of range 0..10");
	EXPECT_ERROR("history_tap = 10\n", "t.conf:1: history_tap: 10 is out of range 0..9");
	EXPECT_ERROR("arena_mib = 0\n", "t.conf:1: arena_mib: 0 is out of range 1..65536");
	EXPECT_ERROR("device_budget_mib = 2000000\n",
		     "t.conf:1: device_budget_mib: 2000000 is out of range 0..1048576");
	EXPECT_ERROR("fps_cap = 1001\n", "t.conf:1: fps_cap: 1001 is out of range 0..1000");
	EXPECT_ERROR("color_alpha = 0\n", "t.conf:1: color_alpha: 0 is out of range (0, 1]");
	EXPECT_ERROR("color_alpha = 1.01\n", "t.conf:1: color_alpha: 1.01 is out of range (0, 1]");
	EXPECT_ERROR("moments_alpha = nan\n",
		     "t.conf:1: moments_alpha: expected a number in (0, 1], got 'nan'");
	EXPECT_ERROR("moments_alpha = 0.5x\n",
		     "t.conf:1: moments_alpha: expected a number in (0, 1], got '0.5x'");
	EXPECT_ERROR("iterations = 3\nhistory_tap = 3\n",
		     "t.conf:2: history_tap 3 must be less than iterations 3");
	EXPECT_ERROR("history_tap = 6\n", "t.conf:1: history_tap 6 must be less than iterations 5");
}

TEST(size_and_mode_errors)
{
	EXPECT_ERROR("size = 64\n", "t.conf:1: size: expected WxH, got '64'");
	EXPECT_ERROR("size = 64x48@60\n", "t.conf:1: size: expected WxH, got '64x48@60'");
	EXPECT_ERROR("size = 0x48\n", "t.conf:1: size: 0x48 is out of range 1x1..16384x16384");
	EXPECT_ERROR("size = 64x16385\n",
		     "t.conf:1: size: 64x16385 is out of range 1x1..16384x16384");
	EXPECT_ERROR("size = 99999999999x2\n", "t.conf:1: size: expected WxH, got '99999999999x2'");
	EXPECT_ERROR("display_mode = big\n",
		     "t.conf:1: display_mode: expected WxH[@Hz] or 'preferred', got 'big'");
	EXPECT_ERROR("display_mode = 640x480@\n",
		     "t.conf:1: display_mode refresh: expected an integer in 1..1000, got ''");
	EXPECT_ERROR("display_mode = 640x480@0\n",
		     "t.conf:1: display_mode refresh: 0 is out of range 1..1000");
	EXPECT_ERROR("present = drm\n",
		     "t.conf:1: present: 'drm' is not one of auto, kms, vk-display, headless");
	EXPECT_ERROR("mode = fancy\n", "t.conf:1: mode: 'fancy' is not one of raw, temporal, svgf");
	EXPECT_ERROR("gbuffer = compute\n", "t.conf:1: gbuffer: 'compute' is not one of raster, trace");
	EXPECT_ERROR("spp = 1\nsplit_lighting = 1\n", "t.conf:2: split_lighting: '1' is not one of no, yes");
	EXPECT_ERROR("split_lighting = YES\n", "t.conf:1: split_lighting: 'YES' is not one of no, yes");
	struct board_profile p;
	CHECK(parse("split_lighting = no\n", &p) == 0 && !p.split_lighting && (p.set & BOARD_BIT(SPLIT_LIGHTING)),
	      "split_lighting = no: %s", msg);
}

TEST(string_errors)
{
	EXPECT_ERROR("name = a b\n",
		     "t.conf:1: name: 'a b' may only hold letters, digits, '.', '_' and '-'");
	EXPECT_ERROR("connector = HDMI-A-1-and-a-very-long-name-indeed\n",
		     "t.conf:1: connector: 'HDMI-A-1-and-a-very-long-name-indeed' is too long "
		     "(at most 31 characters)");
	EXPECT_ERROR("scene = builtin:sponza\n",
		     "t.conf:1: scene: unknown built-in 'builtin:sponza' (there is builtin:cornell)");
	char line[120];
	snprintf(line, sizeof(line), "device = %070d\n", 0);
	char want[200];
	snprintf(want, sizeof(want), "t.conf:1: device: '%070d' is too long (at most 63 characters)", 0);
	EXPECT_ERROR(line, want);
}

/* The command line is a second profile; only what it sets replaces the file's. */
TEST(override_rule)
{
	struct board_profile file, cli;
	CHECK(parse("spp = 4\nsize = 64x48\nmode = raw\n", &file) == 0, "%s", msg);
	board_defaults(&cli);
	CHECK(board_set(A, &cli, "spp", "8", "command line", 0) == 0, "set spp");
	CHECK(board_set(A, &cli, "present", "headless", "command line", 0) == 0, "set present");
	CHECK(cli.set == (BOARD_BIT(SPP) | BOARD_BIT(PRESENT)), "cli set 0x%x", cli.set);
	/* cli's size is its default 320x240, but not set: must not replace 64x48 */
	board_merge(&file, &cli);
	CHECK(file.spp == 8, "spp %u, want the command line's 8", file.spp);
	CHECK(file.present == BOARD_PRESENT_HEADLESS, "present %u", file.present);
	CHECK(file.width == 64 && file.height == 48, "size %ux%u, want the file's 64x48", file.width,
	      file.height);
	CHECK(file.mode == BOARD_MODE_RAW, "mode %u, want the file's raw", file.mode);
	CHECK(file.set == (BOARD_BIT(SPP) | BOARD_BIT(SIZE) | BOARD_BIT(MODE) | BOARD_BIT(PRESENT)),
	      "merged set 0x%x", file.set);
	/* the command line's own messages name it, no line number */
	test_capture_begin();
	int st = board_set(A, &cli, "spp", "zero", "--spp", 0);
	snprintf(msg, sizeof(msg), "%s", test_capture_end());
	CHECK(st == FAUST_EXIT_INPUT, "status %d", st);
	CHECK(strcmp(msg, "--spp: spp: expected an integer in 1..1024, got 'zero'") == 0, "msg '%s'",
	      msg);
	CHECK(cli.spp == 8, "a failed set keeps the old value, spp %u", cli.spp);
}

static int
write_file(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");
	if (!f)
		return -1;
	fputs(text, f);
	return fclose(f);
}

TEST(lookup)
{
	char dir[] = "/tmp/faust-board-XXXXXX";
	CHECK(mkdtemp(dir) != NULL, "mkdtemp");
	char sub[300], path[320];
	snprintf(sub, sizeof(sub), "%s/tiny", dir);
	mkdir(sub, 0755);
	snprintf(path, sizeof(path), "%s/board.conf", sub);
	CHECK(write_file(path, "name = tiny\nspp = 3\n") == 0, "write %s", path);
	setenv("FAUST_BOARD_DIR", dir, 1);
	struct board_profile p;
	CHECK(board_load(A, "tiny", &p) == 0, "load by name");
	CHECK(p.spp == 3 && strcmp(p.name, "tiny") == 0, "spp %u name %s", p.spp, p.name);
	CHECK(p.path && strcmp(p.path, path) == 0, "path %s", p.path ? p.path : "(null)");
	CHECK(board_load(A, path, &p) == 0 && p.spp == 3, "load by path");
	CHECK(board_load(A, "absent-board", &p) == FAUST_EXIT_INPUT, "absent name");
	CHECK(board_load(A, "../etc", &p) != 0, "a name with a slash is a path, and this one is a dir");
	CHECK(board_load(A, "..", &p) == FAUST_EXIT_INPUT, "'..' is no name");
	CHECK(board_load(A, "missing.conf", &p) == FAUST_EXIT_INPUT, "missing .conf path");
	/* the shipped profiles parse, found through ./board (tests run from the repo root) */
	unsetenv("FAUST_BOARD_DIR");
	if (access("board/qemu-x86_64/board.conf", R_OK) == 0) {
		CHECK(board_load(A, "board/qemu-x86_64/board.conf", &p) == 0, "qemu profile");
		CHECK(p.width == 64 && p.height == 48 && p.present == BOARD_PRESENT_KMS && p.spp == 1 &&
			      p.bounces == 2,
		      "qemu profile values %ux%u present %u", p.width, p.height, p.present);
		CHECK(board_load(A, "board/pc-lavapipe/board.conf", &p) == 0 && p.width == 320 &&
			      p.present == BOARD_PRESENT_AUTO,
		      "pc-lavapipe profile");
	}
	unlink(path);
	rmdir(sub);
	rmdir(dir);
}

int
main(void)
{
	A = test_arena(1 << 20);
	RUN(parses_every_key);
	RUN(defaults_when_empty);
	RUN(syntax_errors);
	RUN(number_errors);
	RUN(size_and_mode_errors);
	RUN(string_errors);
	RUN(override_rule);
	RUN(lookup);
	return test_summary("test_board");
}
