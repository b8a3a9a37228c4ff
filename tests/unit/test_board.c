/* test_board.c: board.conf parsing over the settings table: every bad-input
 * class with its exact message, the same message as the command line's for
 * every keyed setting, an empty profile giving exactly the defaults, lookup
 * by name and path, and the override rule (the command line wins). */
#include "board.h"
#include "cli.h"
#include "err.h"
#include "settings.h"
#include "support.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static arena *A;
static char msg[512];

/* c as `faust ARGS...` leaves it (no board yet). */
static int
cli_of(struct cli *c, const char *a1, const char *a2, const char *a3)
{
	char *argv[] = {"faust", (char *)a1, (char *)a2, (char *)a3, NULL};
	int argc = 1 + (a1 != NULL) + (a2 != NULL) + (a3 != NULL);
	test_capture_begin();
	int st = cli_parse(c, argc, argv);
	snprintf(msg, sizeof(msg), "%s", test_capture_end());
	return st;
}

/* Runs board_parse on text over `faust run`'s defaults, then the checks
 * between settings, with stderr captured into msg. */
static int
parse(const char *text, struct cli *c)
{
	cli_of(c, "run", NULL, NULL);
	test_capture_begin();
	int st = board_parse(A, "t.conf", text, strlen(text), c);
	if (st == 0)
		st = settings_check(c);
	snprintf(msg, sizeof(msg), "%s", test_capture_end());
	return st;
}

static void
expect_error(const char *text, const char *want, int file_line)
{
	struct cli c;
	int st = parse(text, &c);
	if (st != FAUST_EXIT_INPUT)
		test_fail_at(__FILE__, file_line, "status %d, want FAUST_EXIT_INPUT for:\n%s", st, text);
	else if (strcmp(msg, want) != 0)
		test_fail_at(__FILE__, file_line, "message\n      got  '%s'\n      want '%s'", msg, want);
}
#define EXPECT_ERROR(text, want) expect_error(text, want, __LINE__)

TEST(parses_every_key)
{
	struct cli c;
	int st = parse("# a comment\n"
		       "\n"
		       "name = tiny-1\n"
		       "size = 64x48   # trailing comment\n"
		       "connector = HDMI-A-1\n"
		       "display_mode = 1024x768@60\n"
		       "present = kms\n"
		       "present_route = copy\n"
		       "card = /dev/dri/card1\n"
		       "  spp=4\n"
		       "bounces = 0\n"
		       "nee = yes\n"
		       "russian_roulette = yes\n"
		       "seed = 7\n"
		       "exposure = -1.5\n"
		       "tlas = refit\n"
		       "tracer = compute\n"
		       "mode = temporal\n"
		       "gbuffer = trace\n"
		       "color_alpha = 0.25\n"
		       "moments_alpha = 1\n"
		       "sigma_z = 2\n"
		       "sigma_n = 64\n"
		       "sigma_l = 8\n"
		       "sigma_l_variance = centre\n"
		       "firefly_clamp = 16\n"
		       "iterations = 4\n"
		       "atrous_kernel = 3x3-once\n"
		       "history_tap = 3\n"
		       "split_lighting = yes\n"
		       "temporal_gradients = yes\n"
		       "pixel_filter = gaussian\n"
		       "taa = off\n"
		       "taa_gamma = 1.5\n"
		       "scene = scenes/a#b.scene\n"
		       "arena_mib = 16\n"
		       "device_budget_mib = 256\n"
		       "fps_cap = 30\n"
		       "stats_every = 2\n"
		       "wait_display = yes\n"
		       "device = 1\r\n",
		       &c);
	CHECK(st == 0, "status %d: %s", st, msg);
	CHECK(strcmp(c.board_name, "tiny-1") == 0, "name %s", c.board_name);
	CHECK(c.render.width == 64 && c.render.height == 48, "size %ux%u", c.render.width, c.render.height);
	CHECK(strcmp(c.connector, "HDMI-A-1") == 0, "connector %s", c.connector);
	CHECK(strcmp(c.display_mode, "1024x768@60") == 0, "display %s", c.display_mode);
	CHECK(c.present == 1 && c.present_route == 1 && strcmp(c.card, "/dev/dri/card1") == 0, "present %u route %u",
	      c.present, c.present_route);
	CHECK(c.render.spp == 4 && c.render.bounces == 0, "spp %u bounces %u", c.render.spp, c.render.bounces);
	CHECK(c.render.nee && c.render.russian_roulette && c.render.seed == 7 && c.render.exposure == -1.5f,
	      "nee/rr/seed/exposure");
	CHECK(c.render.tlas_update == 1 && c.render.mode == 1 && c.render.gbuffer == 1, "tlas %u mode %u gbuffer %u",
	      c.render.tlas_update, c.render.mode, c.render.gbuffer);
	CHECK(c.render.tracer == GPU_TRACER_COMPUTE, "tracer %u", c.render.tracer);
	CHECK(c.render.color_alpha == 0.25f && c.render.moments_alpha == 1.0f, "alphas %g %g",
	      (double)c.render.color_alpha, (double)c.render.moments_alpha);
	CHECK(c.render.sigma_z == 2.0f && c.render.sigma_n == 64.0f && c.render.sigma_l == 8.0f, "sigmas");
	CHECK(c.render.sigma_l_variance == SIGMA_L_CENTRE && c.render.firefly_k == 16.0f && c.render.taa_gamma == 1.5f,
	      "sigma_l_variance %u firefly %g taa_gamma %g", c.render.sigma_l_variance, (double)c.render.firefly_k,
	      (double)c.render.taa_gamma);
	CHECK(c.render.iterations == 4 && c.render.history_tap == 3, "iterations %u tap %u", c.render.iterations,
	      c.render.history_tap);
	CHECK(c.render.atrous_kernel == SVGF_KERNEL_3X3_ONCE, "atrous_kernel %u", c.render.atrous_kernel);
	CHECK(c.render.split_lighting, "split_lighting = yes not taken");
	CHECK(c.render.temporal_gradients, "temporal_gradients = yes not taken");
	CHECK(c.render.pixel_filter == PIXEL_FILTER_GAUSSIAN && c.render.taa == TAA_OFF, "pixel_filter %u taa %u",
	      c.render.pixel_filter, c.render.taa);
	/* '#' not after a blank is part of the value */
	CHECK(strcmp(c.scene, "scenes/a#b.scene") == 0, "scene %s", c.scene);
	CHECK(c.arena_mib == 16 && c.budget_mib == 256 && c.fps_cap == 30 && c.stats_every_s == 2, "mib %u %u %u",
	      c.arena_mib, c.budget_mib, c.fps_cap);
	CHECK(c.wait_display, "wait_display");
	CHECK(strcmp(c.device, "1") == 0, "device '%s'", c.device);
	/* every keyed row was set, on its own line */
	uint32_t keyed = 0, set = 0;
	for (uint32_t i = 0; i < settings_count(); i++) {
		if (!settings_at(i)->key)
			continue;
		keyed++;
		set += c.origin[i] > 0;
	}
	CHECK(set == keyed, "%u of %u keys set", set, keyed);
}

/* An empty profile is exactly the defaults: every row's value as its default
 * text parses to, and as `faust run` with no options has it. */
TEST(empty_is_the_defaults)
{
	struct cli c, plain;
	CHECK(parse("", &c) == 0, "empty file: %s", msg);
	CHECK(cli_of(&plain, "run", NULL, NULL) == 0, "faust run: %s", msg);
	for (uint32_t i = 0; i < settings_count(); i++) {
		const struct setting *s = settings_at(i);
		char got[256], want[256], cli[256];
		settings_format(s, &c, got, sizeof(got));
		settings_format(s, &plain, cli, sizeof(cli));
		const char *d = settings_default(s, CLI_CMD_RUN);
		if (d) {
			struct cli t;
			memset(&t, 0, sizeof(t));
			char err[256];
			CHECK(settings_parse(s, d, &t, NULL, err, sizeof(err)) == 0, "%s: default '%s': %s",
			      s->option ? s->option : s->key, d, err);
			settings_format(s, &t, want, sizeof(want));
		} else {
			snprintf(want, sizeof(want), "%s", s->type == SETTING_FLAG ? "no" : s->none ? s->none : "");
			if (s->type == SETTING_U32)
				snprintf(want, sizeof(want), "0");
		}
		CHECK(strcmp(got, want) == 0 && strcmp(cli, want) == 0, "%s: board '%s', run '%s', default '%s'",
		      s->option ? s->option : s->key, got, cli, want);
		CHECK(c.origin[i] == SETTING_DEFAULT, "%s origin %d", s->key ? s->key : s->option, c.origin[i]);
	}
	CHECK(parse("display_mode = preferred\n", &c) == 0 && c.display_mode == NULL, "preferred: %s", msg);
	CHECK(parse("connector = auto\ndevice = auto\ncard = auto\n", &c) == 0 && !c.connector && !c.device && !c.card,
	      "auto: %s", msg);
	CHECK(parse("scene = builtin:cornell\n", &c) == 0 && c.scene == NULL, "builtin: %s", msg);
}

TEST(syntax_errors)
{
	EXPECT_ERROR("spp = 1\nbogus\n", "t.conf:2: expected 'key = value', got 'bogus'");
	EXPECT_ERROR(" = 3\n", "t.conf:1: expected 'key = value': no key before '='");
	EXPECT_ERROR("\n\nfoo = 1\n", "t.conf:3: unknown key 'foo'");
	EXPECT_ERROR("out = x.png\n", "t.conf:1: unknown key 'out'");
	EXPECT_ERROR("spp =\n", "t.conf:1: spp: no value");
	EXPECT_ERROR("spp = # only a comment\n", "t.conf:1: spp: no value");
	EXPECT_ERROR("spp = 1\n# x\nspp = 2\n", "t.conf:3: duplicate key 'spp' (first given on line 1)");
	char big[1100];
	memset(big, 'a', sizeof(big) - 1);
	big[sizeof(big) - 1] = '\0';
	EXPECT_ERROR(big, "t.conf:1: line too long (at most 1023 characters)");
	struct cli c;
	cli_of(&c, "run", NULL, NULL);
	test_capture_begin();
	int st = board_parse(A, "t.conf", "spp = 1\n\0x", 10, &c);
	test_capture_end();
	CHECK(st == FAUST_EXIT_INPUT, "a NUL byte is bad input");
}

TEST(value_errors)
{
	EXPECT_ERROR("spp = 0\n", "t.conf:1: spp: '0' is not a whole number in 1..65536");
	EXPECT_ERROR("spp = 99999999999999999999999\n",
		     "t.conf:1: spp: '99999999999999999999999' is not a whole number in 1..65536");
	EXPECT_ERROR("spp = -1\n", "t.conf:1: spp: '-1' is not a whole number in 1..65536");
	EXPECT_ERROR("bounces = 257\n", "t.conf:1: bounces: '257' is not a whole number in 0..256");
	/* the renderer has 8 a-trous steps: 9 and 10 are errors, not clamped */
	EXPECT_ERROR("iterations = 10\n", "t.conf:1: iterations: '10' is not a whole number in auto, or 0..8");
	EXPECT_ERROR("color_alpha = 1.01\n", "t.conf:1: color_alpha: '1.01' is not a number in [0, 1]");
	EXPECT_ERROR("moments_alpha = nan\n", "t.conf:1: moments_alpha: 'nan' is not a number in [0, 1]");
	EXPECT_ERROR("sigma_l = 0\n", "t.conf:1: sigma_l: '0' is not a number in (0, 1e+06]");
	EXPECT_ERROR("iterations = 3\nhistory_tap = 4\n", "t.conf:2: history_tap 4 must be at most iterations 3");
	/* iterations auto (the default): a tap names one of the fewest any device runs */
	EXPECT_ERROR("history_tap = 6\n", "t.conf:1: history_tap 6 must be at most iterations auto (5 on CPUs, 5 on GPUs)");
	EXPECT_ERROR("iterations = 5\nhistory_tap = 6\n", "t.conf:2: history_tap 6 must be at most iterations 5");
	EXPECT_ERROR("iterations = some\n", "t.conf:1: iterations: 'some' is not a whole number in auto, or 0..8");
	EXPECT_ERROR("pixel_filter = tent\n", "t.conf:1: pixel_filter: 'tent' is not one of box, gaussian, none");
	EXPECT_ERROR("taa = 1\n", "t.conf:1: taa: '1' is not one of auto, on, off");
	EXPECT_ERROR("size = 64\n", "t.conf:1: size: '64' is not WxH, each side in 1..16384");
	EXPECT_ERROR("size = 0x48\n", "t.conf:1: size: '0x48' is not WxH, each side in 1..16384");
	EXPECT_ERROR("display_mode = 640x480@0\n",
		     "t.conf:1: display_mode: '640x480@0' is not preferred, WxH or WxH@Hz (Hz 1..1000)");
	EXPECT_ERROR("present = drm\n", "t.conf:1: present: 'drm' is not one of auto, kms, vk-display, headless");
	EXPECT_ERROR("split_lighting = 1\n", "t.conf:1: split_lighting: '1' is not one of yes, no");
	EXPECT_ERROR("name = a b\n", "t.conf:1: name: 'a b' may only hold letters, digits, '.', '_' and '-'");
	EXPECT_ERROR("connector = HDMI-A-1-and-a-very-long-name-indeed\n",
		     "t.conf:1: connector: 'HDMI-A-1-and-a-very-long-name-indeed' is too long (at most 31 characters)");
	EXPECT_ERROR("scene = builtin:sponza\n",
		     "t.conf:1: scene: 'builtin:sponza' is no built-in scene (there is builtin:cornell)");
	/* an unset tap follows fewer iterations down; a set one does not */
	struct cli c;
	CHECK(parse("iterations = 0\n", &c) == 0 && cli_finish(&c) == 0 && c.render.history_tap == 0,
	      "iterations 0 alone: %s (tap %u)", msg, c.render.history_tap);
}

/* For every keyed setting, a bad value gets the same message from a board
 * line as from its option (the board adds file:line and names the key). */
TEST(board_and_command_line_agree)
{
	static const char *const bad[] = {"0", "-3", "nope", "1e99", "9x9x9", "builtin:x", "a b", ""};
	uint32_t compared = 0;
	for (uint32_t i = 0; i < settings_count(); i++) {
		const struct setting *s = settings_at(i);
		if (!s->key || !s->option || s->type == SETTING_FLAG)
			continue;
		for (size_t b = 0; b < ARRAY_SIZE(bad); b++) {
			struct cli c;
			char text[128], board_msg[512], want[512];
			snprintf(text, sizeof(text), "%s = %s\n", s->key, bad[b]);
			if (!bad[b][0] || parse(text, &c) == 0)
				continue; /* a good value for this setting */
			snprintf(board_msg, sizeof(board_msg), "%s", msg);
			char opt[128];
			snprintf(opt, sizeof(opt), "%s=%s", s->option, bad[b]);
			int st = cli_of(&c, "run", opt, NULL);
			CHECK(st == FAUST_EXIT_USAGE, "%s: status %d", opt, st);
			/* "faust: --spp: BODY (see faust --help)" and "t.conf:1: spp: BODY" */
			const char *body = strstr(msg, ": '");
			const char *bbody = strstr(board_msg, ": '");
			snprintf(want, sizeof(want), "faust: %s%s (see faust --help)", s->option, bbody ? bbody : "?");
			CHECK(body && strcmp(msg, want) == 0, "%s\n      cli   '%s'\n      board '%s'", opt, msg, board_msg);
			compared++;
		}
	}
	CHECK(compared >= 40, "only %u bad values compared", compared);
}

/* The command line wins over the board, which wins over the defaults. */
TEST(override_rule)
{
	struct cli c;
	CHECK(cli_of(&c, "run", "--spp=8", "--no-nee") == 0, "%s", msg);
	test_capture_begin();
	int st = board_parse(A, "t.conf", "spp = 4\nsize = 64x48\nnee = yes\n", strlen("spp = 4\nsize = 64x48\nnee = yes\n"), &c);
	test_capture_end();
	CHECK(st == 0, "board over the command line");
	CHECK(c.render.spp == 8 && c.origin[settings_index(settings_find_key("spp"))] == SETTING_CLI, "spp %u", c.render.spp);
	CHECK(!c.render.nee, "--no-nee beats the board's nee = yes");
	CHECK(c.render.width == 64 && c.origin[settings_index(settings_find_key("size"))] == 2, "size from line 2");
	/* a value the command line gave is still checked on the board */
	cli_of(&c, "run", "--spp=8", NULL);
	test_capture_begin();
	st = board_parse(A, "t.conf", "spp = 0\n", strlen("spp = 0\n"), &c);
	snprintf(msg, sizeof(msg), "%s", test_capture_end());
	CHECK(st == FAUST_EXIT_INPUT && c.render.spp == 8, "bad board value under a given option: %d %s", st, msg);
	/* a tap from the command line past a board's iterations: a usage error */
	cli_of(&c, "run", "--history-tap=4", NULL);
	test_capture_begin();
	st = board_parse(A, "t.conf", "iterations = 3\n", strlen("iterations = 3\n"), &c);
	if (st == 0)
		st = settings_check(&c);
	snprintf(msg, sizeof(msg), "%s", test_capture_end());
	CHECK(st == FAUST_EXIT_USAGE && strcmp(msg, "faust: --history-tap 4 must be at most --iterations 3 (see faust --help)") == 0,
	      "%d '%s'", st, msg);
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
	struct cli c;
	cli_of(&c, "run", NULL, NULL);
	CHECK(board_load(A, "tiny", &c) == 0, "load by name");
	CHECK(c.render.spp == 3 && strcmp(c.board_name, "tiny") == 0, "spp %u name %s", c.render.spp, c.board_name);
	CHECK(c.board_path && strcmp(c.board_path, path) == 0, "path %s", c.board_path ? c.board_path : "(null)");
	cli_of(&c, "run", NULL, NULL);
	CHECK(board_load(A, path, &c) == 0 && c.render.spp == 3, "load by path");
	test_capture_begin();
	CHECK(board_load(A, "absent-board", &c) == FAUST_EXIT_INPUT, "absent name");
	CHECK(board_load(A, "../etc", &c) != 0, "a name with a slash is a path, and this one is a dir");
	CHECK(board_load(A, "..", &c) == FAUST_EXIT_INPUT, "'..' is no name");
	CHECK(board_load(A, "missing.conf", &c) == FAUST_EXIT_INPUT, "missing .conf path");
	test_capture_end();
	/* the installed directory is found from the binary's own path */
	char inst[4096];
	CHECK(board_installed_dir(inst, sizeof(inst)) == 0 && strstr(inst, "/share/faust/board"), "installed dir %s", inst);
	/* the shipped profiles parse, found through ./board (tests run from the repo root) */
	unsetenv("FAUST_BOARD_DIR");
	if (access("board/qemu-x86_64/board.conf", R_OK) == 0) {
		cli_of(&c, "run", NULL, NULL);
		CHECK(board_load(A, "board/qemu-x86_64/board.conf", &c) == 0 && settings_check(&c) == 0, "qemu profile");
		CHECK(c.render.width == 64 && c.render.height == 48 && c.present == 1 && c.render.spp == 1 &&
			      c.render.bounces == 2,
		      "qemu profile values %ux%u present %u", c.render.width, c.render.height, c.present);
		cli_of(&c, "run", NULL, NULL);
		CHECK(board_load(A, "board/pc-lavapipe/board.conf", &c) == 0 && settings_check(&c) == 0 &&
			      c.render.width == 320 && c.present == 0,
		      "pc-lavapipe profile");
		/* chosen from the sweep's front (docs/accuracy.md, Defaults): temporal with NEE; the
		 * default history tap, 0, for whoever sets mode = svgf */
		CHECK(c.render.mode == 1 && c.render.history_tap == 0 && c.render.nee, "pc-lavapipe: mode %u tap %u nee %d",
		      c.render.mode, c.render.history_tap, c.render.nee);
	}
	unlink(path);
	rmdir(sub);
	rmdir(dir);
}

int
main(void)
{
	A = test_arena(1 << 20);
	unsetenv("FAUST_VALIDATE"); /* the tests' environment turns --validate on */
	RUN(parses_every_key);
	RUN(empty_is_the_defaults);
	RUN(syntax_errors);
	RUN(value_errors);
	RUN(board_and_command_line_agree);
	RUN(override_rule);
	RUN(lookup);
	return test_summary("test_board");
}
