/* cli.c: option table, parser and help (see cli.h). */
#include "cli.h"

#include "dump.h"

#include "board.h"
#include "err.h"
#include "present.h"
#include "svgf.h"
#include "mem.h"
#include "shared.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum arg_kind { ARG_FLAG, ARG_U32, ARG_FLOAT, ARG_STRING, ARG_SIZE, ARG_TLAS, ARG_PRESENT, ARG_ROUTE, ARG_MODE, ARG_GBUFFER };

#define CMD(id) (1u << CLI_CMD_##id)
#define RENDERING (CMD(RENDER) | CMD(BENCH) | CMD(RUN))
#define PLANNING (RENDERING | CMD(MEMREPORT)) /* options that change the memory plan */
#define REFACC (CMD(REFERENCE) | CMD(ACCURACY))

struct option {
	const char *name;
	enum arg_kind kind;
	size_t offset;      /* into struct cli */
	uint32_t commands;  /* bit per command it applies to */
	uint32_t min, max;  /* ARG_U32 range */
	const char *arg;    /* argument name for help */
	const char *help;
};

#define OFF(field) offsetof(struct cli, field)

static const struct option options[] = {
	{"--scene", ARG_STRING, OFF(scene), PLANNING | CMD(INFO) | REFACC, 0, 0, "FILE", "scene file (default: the built-in Cornell box)"},
	{"--size", ARG_SIZE, OFF(render.width), PLANNING | CMD(SELFTEST) | REFACC, 1, 16384, "WxH", "internal resolution (default 320x240)"},
	{"--frames", ARG_U32, OFF(frames), RENDERING | CMD(ACCURACY), 1, 100000000, "N", "frames to render (render: 1, bench: 30, run: until signalled)"},
	{"--spp", ARG_U32, OFF(render.spp), RENDERING | CMD(SELFTEST) | CMD(REFERENCE), 1, 65536, "N", "samples per pixel per frame (default 4)"},
	{"--bounces", ARG_U32, OFF(render.bounces), RENDERING | CMD(SELFTEST) | CMD(REFERENCE), 0, PT_MAX_BOUNCES, "N", "bounces after the primary hit (default 32)"},
	{"--seed", ARG_U32, OFF(render.seed), RENDERING | REFACC, 0, UINT32_MAX, "N", "random seed (default 0)"},
	{"--exposure", ARG_FLOAT, OFF(render.exposure), RENDERING, 0, 0, "STOPS", "exposure before the tonemap (default 0)"},
	{"--accumulate", ARG_FLAG, OFF(render.accumulate), PLANNING, 0, 0, NULL, "average all frames (compensated sums)"},
	{"--russian-roulette", ARG_FLAG, OFF(render.russian_roulette), RENDERING | REFACC, 0, 0, NULL, "end paths randomly after 3 bounces (unbiased)"},
	{"--general", ARG_FLAG, OFF(render.force_general), RENDERING, 0, 0, NULL, "build the general pipeline variant, not the scene's"},
	{"--tlas", ARG_TLAS, OFF(render.tlas_update), PLANNING, 0, 0, "auto|refit|rebuild", "TLAS update for moving scenes"},
	/* >>SVGF */
	{"--mode", ARG_MODE, OFF(render.mode), PLANNING, 0, 0, "raw|temporal|svgf", "denoising: none, temporal accumulation, or SVGF (default raw)"},
	{"--gbuffer", ARG_GBUFFER, OFF(render.gbuffer), PLANNING, 0, 0, "raster|trace", "SVGF G-buffer: raster pass, or the path tracer's primary hits (default raster)"},
	{"--iterations", ARG_U32, OFF(render.iterations), PLANNING, 0, SV_MAX_ITERATIONS, "N", "SVGF a-trous iterations (default 5)"},
	{"--history-tap", ARG_U32, OFF(render.history_tap), RENDERING, 0, SV_MAX_ITERATIONS, "K", "SVGF colour history after iteration K, 0 = unfiltered (default 1)"},
	{"--color-alpha", ARG_FLOAT, OFF(render.color_alpha), RENDERING, 0, 0, "A", "temporal colour EMA weight in 0..1 (default 0.2)"},
	{"--sigma-z", ARG_FLOAT, OFF(render.sigma_z), RENDERING, 0, 0, "S", "SVGF depth edge-stopping scale (default 1)"},
	{"--sigma-n", ARG_FLOAT, OFF(render.sigma_n), RENDERING, 0, 0, "S", "SVGF normal edge-stopping exponent (default 128)"},
	{"--sigma-l", ARG_FLOAT, OFF(render.sigma_l), RENDERING, 0, 0, "S", "SVGF luminance edge-stopping scale (default 4)"},
	{"--moments-alpha", ARG_FLOAT, OFF(render.moments_alpha), RENDERING, 0, 0, "A", "temporal moments EMA weight in 0..1 (default 0.2)"},
	{"--split-lighting", ARG_FLAG, OFF(render.split_lighting), PLANNING, 0, 0, NULL, "temporal/svgf: filter direct and indirect light apart (raw: no effect)"},
	{"--out", ARG_STRING, OFF(out), CMD(RENDER) | REFACC, 0, 0, "PATH", "output .png or .pfm; a %d writes every frame (default faust.png)"},
	{"--view", ARG_STRING, OFF(view), CMD(RENDER), 0, 0, "NAME", "write an SVGF buffer instead: motion|depth|normal|id|albedo|variance|history|iteration:K"},
	{"--dump", ARG_STRING, OFF(dump_dir), CMD(RENDER), 0, 0, "DIR", "write every SVGF input and output of each frame as PFM, listed in DIR/index.json"},
	{"--device", ARG_STRING, OFF(device), PLANNING | CMD(SELFTEST) | REFACC, 0, 0, "NAME|INDEX", "Vulkan device (default: a GPU with ray tracing, else lavapipe)"},
	{"--validate", ARG_FLAG, OFF(validate), PLANNING | CMD(SELFTEST) | REFACC, 0, 0, NULL, "VK_LAYER_KHRONOS_validation on; any error exits 8 (also FAUST_VALIDATE=1)"},
	{"--arena-mib", ARG_U32, OFF(arena_mib), ~0u, MEM_MIN_MIB, 1u << 20, "N", "host memory reserved at start (default 512)"},
	{"--budget-mib", ARG_U32, OFF(budget_mib), PLANNING | CMD(SELFTEST), 1, 1u << 24, "N", "device memory budget: refuse plans above it"},
	{"--memory-report", ARG_FLAG, OFF(memory_report), CMD(RENDER), 0, 0, NULL, "print the memory report of the allocated plan after rendering"},
	{"--json", ARG_FLAG, OFF(json), CMD(MEMREPORT) | CMD(RENDER) | CMD(BENCH) | CMD(SELFTEST), 0, 0, NULL, "JSON output (memory report, bench table)"},
	{"--sizes", ARG_STRING, OFF(sizes), CMD(MEMREPORT), 0, 0, "WxH,WxH,...", "also plan these sizes: table of totals, largest that fits"},
	{"--svg", ARG_STRING, OFF(svg), CMD(MEMREPORT), 0, 0, "FILE", "write a bar chart of bytes per pass (one bar per --sizes entry)"},
	{"--readback", ARG_FLAG, OFF(memreport_readback), CMD(MEMREPORT), 0, 0, NULL, "plan as render, selftest, reference and accuracy do: with the readback buffers (default: as run)"},
	{"--board", ARG_STRING, OFF(board), PLANNING | CMD(SELFTEST), 0, 0, "NAME|PATH", "board profile (board/NAME/board.conf); options given here override it"},
	{"--present", ARG_PRESENT, OFF(present), CMD(RUN), 0, 0, "auto|kms|vk-display|headless", "where frames go (default auto)"},
	{"--present-route", ARG_ROUTE, OFF(present_route), CMD(RUN), 0, 0, "auto|copy|import", "kms: copy through the CPU, or import the scanout dma-buf"},
	{"--card", ARG_STRING, OFF(card), CMD(RUN), 0, 0, "PATH", "DRM card (default: the first with a connected display)"},
	{"--connector", ARG_STRING, OFF(connector), CMD(RUN), 0, 0, "NAME", "display connector, e.g. HDMI-A-1 (default: first connected)"},
	{"--display-mode", ARG_STRING, OFF(display_mode), CMD(RUN), 0, 0, "WxH[@Hz]", "display mode (default: the preferred one)"},
	{"--duration", ARG_U32, OFF(duration_s), CMD(RUN), 1, 1u << 30, "S", "stop after S seconds"},
	{"--fps-cap", ARG_U32, OFF(fps_cap), CMD(RUN), 1, 1000, "N", "at most N frames a second (default: the display's pace)"},
	{"--stats-every", ARG_U32, OFF(stats_every_s), CMD(RUN), 1, 3600, "S", "seconds between stats lines on stderr (default 5)"},
	{"--fixed-time", ARG_FLAG, OFF(fixed_time), CMD(RUN), 0, 0, NULL, "time = frame x time step, not the clock (tests)"},
	{"--soak", ARG_U32, OFF(soak), CMD(RUN), 11, 100000000, "N", "run N frames, print the memory counters at frame 10 and at the end; exit 1 if any grew"},
	{"--hold", ARG_FLAG, OFF(hold), CMD(RUN), 0, 0, NULL, "after the last frame keep it on screen until signalled"},
	/* >>accuracy: the same names as lists for the sweep (the parser picks the entry for the command) */
	{"--nee", ARG_FLAG, OFF(render.nee), PLANNING | CMD(SELFTEST) | CMD(REFERENCE), 0, 0, NULL, "next event estimation with MIS (light sampling)"},
	{"--frame", ARG_U32, OFF(ref_frame), CMD(REFERENCE), 0, 100000000, "K", "the frame whose time the reference shows (default 0)"},
	{"--ref", ARG_STRING, OFF(ref), CMD(ACCURACY), 0, 0, "F.pfm", "reference image (default: render one, 1024 spp, cached in --out)"},
	{"--spp", ARG_STRING, OFF(acc_spp), CMD(ACCURACY), 0, 0, "LIST", "samples per pixel per frame, comma list (default 1,4)"},
	{"--bounces", ARG_STRING, OFF(acc_bounces), CMD(ACCURACY), 0, 0, "LIST", "bounces (default 4)"},
	{"--nee", ARG_STRING, OFF(acc_nee), CMD(ACCURACY), 0, 0, "LIST", "0 and/or 1 (default 0,1)"},
	{"--mode", ARG_STRING, OFF(acc_mode), CMD(ACCURACY), 0, 0, "LIST", "raw, temporal, svgf (default raw,svgf)"},
	{"--iterations", ARG_STRING, OFF(acc_iterations), CMD(ACCURACY), 0, 0, "LIST", "a-trous iterations, svgf only (default 5)"},
	{"--history-tap", ARG_STRING, OFF(acc_history_tap), CMD(ACCURACY), 0, 0, "LIST", "svgf history tap (default 1)"},
	{"--color-alpha", ARG_STRING, OFF(acc_color_alpha), CMD(ACCURACY), 0, 0, "LIST", "temporal colour EMA weight (default 0.2)"},
	{"--split-lighting", ARG_STRING, OFF(acc_split), CMD(ACCURACY), 0, 0, "LIST", "0 and/or 1, temporal and svgf only (default 0,1)"},
	{"--help", ARG_FLAG, OFF(help), ~0u, 0, 0, NULL, "help for the command"},
};

static const char *const command_names[] = {
#define X(id, name, text) [CLI_CMD_##id] = name,
	CLI_COMMAND_LIST(X)
#undef X
};
static const char *const command_texts[] = {
#define X(id, name, text) [CLI_CMD_##id] = text,
	CLI_COMMAND_LIST(X)
#undef X
};

void
cli_usage(FILE *out, uint32_t command)
{
	if (command >= CLI_CMD_COUNT || command == CLI_CMD_HELP) {
		fprintf(out, "usage: faust COMMAND [OPTIONS]\n\ncommands:\n");
		for (uint32_t i = 0; i < CLI_CMD_COUNT; i++)
			fprintf(out, "  %-10s %s\n", command_names[i], command_texts[i]);
		fprintf(out, "\n'faust COMMAND --help' lists a command's options.\n\nexit codes:\n");
#define X(name, code, text) fprintf(out, "  %d  %s\n", code, text);
		FAUST_EXIT_LIST(X)
#undef X
		return;
	}
	fprintf(out, "usage: faust %s [OPTIONS]\n%s\n\noptions:\n", command_names[command], command_texts[command]);
	for (size_t i = 0; i < ARRAY_SIZE(options); i++) {
		const struct option *o = &options[i];
		if (!(o->commands & (1u << command)))
			continue;
		char lhs[64];
		snprintf(lhs, sizeof(lhs), "%s%s%s", o->name, o->arg ? " " : "", o->arg ? o->arg : "");
		fprintf(out, "  %-30s %s\n", lhs, o->help);
	}
	if (command == CLI_CMD_RENDER)
		fprintf(out, "\n%s", dump_view_help);
}

static int __attribute__((format(printf, 1, 2)))
usage_error(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	fprintf(stderr, "faust: ");
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fprintf(stderr, " (see faust --help)\n");
	return FAUST_EXIT_USAGE;
}

static int
parse_u32(const char *s, uint32_t *out)
{
	char *end;
	errno = 0;
	if (!s[0] || s[0] == '-')
		return -1;
	unsigned long long v = strtoull(s, &end, 10);
	if (errno || *end || v > UINT32_MAX)
		return -1;
	*out = (uint32_t)v;
	return 0;
}

static int
set_option(struct cli *c, const struct option *o, const char *val)
{
	uint8_t *base = (uint8_t *)c;
	switch (o->kind) {
	case ARG_FLAG:
		*(bool *)(base + o->offset) = true;
		return 0;
	case ARG_STRING:
		*(const char **)(base + o->offset) = val;
		return 0;
	case ARG_U32: {
		uint32_t v;
		if (parse_u32(val, &v) || v < o->min || v > o->max) {
			char range[64];
			snprintf(range, sizeof(range), "%u..%u", o->min, o->max);
			fprintf(stderr, "faust: %s: '%s' is not a whole number in %s (see faust --help)\n", o->name,
				val, range);
			return FAUST_EXIT_USAGE;
		}
		*(uint32_t *)(base + o->offset) = v;
		return 0;
	}
	case ARG_FLOAT: {
		char *end;
		errno = 0;
		double d = strtod(val, &end);
		if (errno || *end || !val[0] || !isfinite(d) || fabs(d) > 1e30)
			return usage_error("%s: '%s' is not a finite number", o->name, val);
		*(float *)(void *)(base + o->offset) = (float)d;
		return 0;
	}
	case ARG_SIZE: {
		uint32_t w, h;
		char buf[64];
		snprintf(buf, sizeof(buf), "%s", val);
		char *x = strchr(buf, 'x');
		if (!x)
			return usage_error("%s: '%s' is not WxH", o->name, val);
		*x = '\0';
		if (parse_u32(buf, &w) || parse_u32(x + 1, &h) || w < o->min || h < o->min || w > o->max ||
		    h > o->max)
			return usage_error("%s: '%s' is not WxH with each side in 1..16384", o->name, val);
		uint32_t *dst = (uint32_t *)(base + o->offset);
		dst[0] = w; /* width, then height: adjacent in render_options */
		dst[1] = h;
		return 0;
	}
	case ARG_PRESENT:
	case ARG_ROUTE: {
		static const char *const presents[] = {"auto", "kms", "vk-display", "headless"};
		static const char *const routes[] = {"auto", "copy", "import"};
		const char *const *names = o->kind == ARG_PRESENT ? presents : routes;
		uint32_t count = o->kind == ARG_PRESENT ? 4 : 3;
		for (uint32_t i = 0; i < count; i++)
			if (strcmp(val, names[i]) == 0) {
				*(uint32_t *)(base + o->offset) = i;
				return 0;
			}
		return usage_error("%s: '%s' is not one of %s", o->name, val,
				   o->kind == ARG_PRESENT ? "auto, kms, vk-display, headless" : "auto, copy, import");
	}
	case ARG_TLAS: {
		static const char *const modes[] = {"auto", "refit", "rebuild"};
		for (uint32_t i = 0; i < ARRAY_SIZE(modes); i++)
			if (strcmp(val, modes[i]) == 0) {
				*(uint32_t *)(base + o->offset) = i;
				return 0;
			}
		return usage_error("%s: '%s' is not auto, refit or rebuild", o->name, val);
	}
	case ARG_MODE: {
		static const char *const modes[] = {"raw", "temporal", "svgf"};
		for (uint32_t i = 0; i < ARRAY_SIZE(modes); i++)
			if (strcmp(val, modes[i]) == 0) {
				*(uint32_t *)(base + o->offset) = i;
				return 0;
			}
		return usage_error("%s: '%s' is not raw, temporal or svgf", o->name, val);
	}
	case ARG_GBUFFER:
		if (strcmp(val, "raster") == 0 || strcmp(val, "trace") == 0) {
			*(uint32_t *)(base + o->offset) = strcmp(val, "raster") == 0 ? GBUFFER_RASTER : GBUFFER_TRACE;
			return 0;
		}
		return usage_error("%s: '%s' is not raster or trace", o->name, val);
	}
	return FAUST_EXIT_USAGE;
}

_Static_assert(ARRAY_SIZE(options) <= 64, "cli.given has a bit per option");
_Static_assert((int)BOARD_MODE_RAW == (int)SVGF_MODE_RAW && (int)BOARD_MODE_TEMPORAL == (int)SVGF_MODE_TEMPORAL &&
		       (int)BOARD_MODE_SVGF == (int)SVGF_MODE_SVGF,
	       "board modes are the renderer's");
_Static_assert((int)BOARD_PRESENT_KMS == (int)PRESENT_KMS && (int)BOARD_PRESENT_HEADLESS == (int)PRESENT_HEADLESS,
	       "board present values are present.h's");

bool
cli_given(const struct cli *c, const char *name)
{
	/* a name can have one entry per command family (accuracy's lists) */
	bool any = false;
	for (size_t i = 0; i < ARRAY_SIZE(options); i++)
		if (strcmp(options[i].name, name) == 0)
			any |= (c->given >> i) & 1;
	return any;
}

void
cli_apply_board(struct cli *c, const struct board_profile *b)
{
#define FROM_BOARD(key, opt) ((b->set & BOARD_BIT(key)) && !cli_given(c, opt))
	if (FROM_BOARD(SIZE, "--size")) {
		c->render.width = b->width;
		c->render.height = b->height;
	}
	if (FROM_BOARD(SPP, "--spp"))
		c->render.spp = b->spp;
	if (FROM_BOARD(BOUNCES, "--bounces"))
		c->render.bounces = b->bounces;
	if (FROM_BOARD(SCENE, "--scene"))
		c->scene = b->scene;
	if (FROM_BOARD(ARENA_MIB, "--arena-mib"))
		c->arena_mib = b->arena_mib;
	if (FROM_BOARD(DEVICE_BUDGET_MIB, "--budget-mib")) {
		c->budget_mib = b->device_budget_mib;
		c->render.device_budget = (VkDeviceSize)c->budget_mib << 20;
	}
	if (FROM_BOARD(DEVICE, "--device"))
		c->device = b->device;
	if (FROM_BOARD(CONNECTOR, "--connector"))
		c->connector = b->connector;
	if (FROM_BOARD(DISPLAY_MODE, "--display-mode") && b->display_width) {
		if (b->display_refresh)
			snprintf(c->display_mode_buf, sizeof(c->display_mode_buf), "%ux%u@%u", b->display_width,
				 b->display_height, b->display_refresh);
		else
			snprintf(c->display_mode_buf, sizeof(c->display_mode_buf), "%ux%u", b->display_width,
				 b->display_height);
		c->display_mode = c->display_mode_buf;
	}
	if (FROM_BOARD(PRESENT, "--present"))
		c->present = b->present;
	if (FROM_BOARD(FPS_CAP, "--fps-cap"))
		c->fps_cap = b->fps_cap;
	if (FROM_BOARD(MODE, "--mode"))
		c->render.mode = b->mode; /* board_mode and svgf_mode share their order */
	if (FROM_BOARD(GBUFFER, "--gbuffer"))
		c->render.gbuffer = b->gbuffer; /* board_gbuffer and gbuffer_source share their order */
	if (FROM_BOARD(COLOR_ALPHA, "--color-alpha"))
		c->render.color_alpha = b->color_alpha;
	if (FROM_BOARD(MOMENTS_ALPHA, "--moments-alpha"))
		c->render.moments_alpha = b->moments_alpha;
	if (FROM_BOARD(ITERATIONS, "--iterations"))
		c->render.iterations = b->iterations;
	if (FROM_BOARD(HISTORY_TAP, "--history-tap"))
		c->render.history_tap = b->history_tap;
	if (FROM_BOARD(SPLIT_LIGHTING, "--split-lighting"))
		c->render.split_lighting = b->split_lighting;
#undef FROM_BOARD
}

_Static_assert(offsetof(struct render_options, height) == offsetof(struct render_options, width) + sizeof(uint32_t),
	       "--size writes width and height together");

int
cli_parse(struct cli *c, int argc, char **argv)
{
	memset(c, 0, sizeof(*c));
	c->command = CLI_CMD_HELP;
	c->frames = 0; /* the command's default: render 1, bench 30, run forever */
	c->arena_mib = MEM_DEFAULT_MIB;
	c->out = "faust.png";
	c->render.width = 320;
	c->render.height = 240;
	c->render.spp = PT_DEFAULT_SPP;
	c->render.bounces = PT_DEFAULT_BOUNCES;
	c->render.iterations = 5;
	c->render.history_tap = 1;
	c->render.color_alpha = 0.2f;
	c->render.moments_alpha = 0.2f;
	c->render.sigma_z = SV_SIGMA_Z;
	c->render.sigma_n = SV_SIGMA_N;
	c->render.sigma_l = SV_SIGMA_L;
	const char *v = getenv("FAUST_VALIDATE");
	c->validate = v && strcmp(v, "1") == 0;

	c->stats_every_s = 5;
	int i = 1;
	/* faust with no command, or only options, is the kiosk */
	if (argc == 1 || argv[1][0] == '-')
		c->command = CLI_CMD_RUN;
	if (argc > 1 && argv[1][0] != '-') {
		uint32_t k;
		for (k = 0; k < CLI_CMD_COUNT; k++)
			if (strcmp(argv[1], command_names[k]) == 0)
				break;
		if (k == CLI_CMD_COUNT)
			return usage_error("unknown command '%s'", argv[1]);
		c->command = k;
		i = 2;
	}
	if (c->command == CLI_CMD_SELFTEST) { /* fast enough to run at boot */
		c->render.width = 64;
		c->render.height = 48;
		c->render.bounces = 8;
	}
	for (; i < argc; i++) {
		const char *arg = argv[i];
		const char *eq = strchr(arg, '=');
		size_t len = eq ? (size_t)(eq - arg) : strlen(arg);
		const struct option *o = NULL;
		for (size_t k = 0; k < ARRAY_SIZE(options); k++)
			if (strlen(options[k].name) == len && strncmp(options[k].name, arg, len) == 0 &&
			    (!o || (options[k].commands & (1u << c->command))))
				o = &options[k];
		if (!o)
			return usage_error("unknown option '%s'", arg);
		if (!(o->commands & (1u << c->command)))
			return usage_error("%s does not apply to '%s'", o->name, command_names[c->command]);
		const char *val = NULL;
		if (o->kind != ARG_FLAG) {
			if (eq)
				val = eq + 1;
			else if (i + 1 < argc)
				val = argv[++i];
			else
				return usage_error("%s needs an argument (%s)", o->name, o->arg);
		} else if (eq) {
			return usage_error("%s takes no argument", o->name);
		}
		TRY(set_option(c, o, val));
		c->given |= 1ull << (o - options);
	}
	if (c->help) {
		cli_usage(stdout, c->command);
		return 0;
	}
	c->render.device_budget = (VkDeviceSize)c->budget_mib << 20;
	if (c->command == CLI_CMD_RENDER && c->frames == 0)
		c->frames = 1;
	if (c->command == CLI_CMD_BENCH) {
		c->render.count_rays = true;
		if (c->frames == 0)
			c->frames = 30; /* a median wants more than one sample */
	}
	if (!(c->render.color_alpha >= 0.0f && c->render.color_alpha <= 1.0f) ||
	    !(c->render.moments_alpha >= 0.0f && c->render.moments_alpha <= 1.0f))
		return usage_error("--color-alpha and --moments-alpha must lie in 0..1");
	if (!(c->render.sigma_z > 0.0f) || !(c->render.sigma_n >= 1.0f) || !(c->render.sigma_l > 0.0f))
		return usage_error("--sigma-z and --sigma-l must be > 0, --sigma-n >= 1");
	return 0;
}
