/* cli.h: faust's command line: the command, its options, and --help.
 *
 * One table (cli.c, options[]) lists every option with its argument kind,
 * the commands it applies to and its help line; parsing and --help both read
 * it. A usage error prints one line and returns FAUST_EXIT_USAGE (2).
 * Does not: act on the options (main.c).
 */
#ifndef FAUST_CLI_H
#define FAUST_CLI_H

#include "renderer.h"

#include <stdbool.h>
#include <stdint.h>

#define CLI_COMMAND_LIST(X)                                                    \
	X(RENDER, "render", "render frames headless and write the last (or each) to a file") \
	X(RUN, "run", "the kiosk: render and present until SIGINT/SIGTERM (what faust with no command does)") \
	X(BENCH, "bench", "time every pass over frames: GPU ms (median, min, max), FPS, rays per second") \
	X(DEVICES, "devices", "list Vulkan devices and whether each can run faust")   \
	X(INFO, "info", "print a scene's feature set, chosen variants, triangle and instance counts") \
	X(MEMREPORT, "memreport", "print the device and host memory plan without rendering") \
	X(SELFTEST, "selftest", "power-on self-test, offscreen (default 64x48, 8 bounces); exit 1 on a failure") \
	X(REFERENCE, "reference", "accumulate frame K to N samples per pixel; write F.pfm and F.pfm.json") \
	X(ACCURACY, "accuracy", "sweep settings: GPU ms per frame and error vs a reference; CSV, JSON, table, plots") \
	X(HELP, "help", "this help")

enum cli_command {
#define X(id, name, text) CLI_CMD_##id,
	CLI_COMMAND_LIST(X)
#undef X
	CLI_CMD_COUNT
};

struct cli {
	uint32_t command;
	const char *scene;      /* NULL: built-in Cornell box */
	const char *out;        /* render: output path, .png or .pfm; may hold one %d */
	const char *view, *dump_dir; /* render --view NAME, --dump DIR (dump.h) */
	const char *device;
	uint32_t frames;
	uint32_t arena_mib;
	uint32_t budget_mib;
	bool validate;
	bool help;
	/* memreport, and render --memory-report */
	bool memory_report;
	bool json;
	const char *sizes;
	const char *svg;
	bool memreport_readback; /* memreport --readback: plan as render does */
	/* run: the kiosk */
	const char *board;
	uint32_t present;       /* enum present_backend */
	uint32_t present_route; /* enum present_route; 0 automatic */
	const char *card;
	const char *connector;
	const char *display_mode;
	char display_mode_buf[32];
	uint32_t duration_s;
	uint32_t fps_cap;
	uint32_t stats_every_s;
	bool fixed_time;
	uint32_t soak;          /* run: N frames, then the memory counters; fails if they grew */
	bool hold;
	/* >>accuracy: reference and sweep (accuracy.h, reference.h) */
	uint32_t ref_frame;     /* reference --frame K */
	const char *ref;        /* accuracy --ref F.pfm */
	const char *acc_spp, *acc_bounces, *acc_nee, *acc_mode; /* comma lists */
	const char *acc_iterations, *acc_history_tap, *acc_color_alpha, *acc_split;
	uint64_t given;         /* bit i: options[i] was on the command line */
	struct render_options render;
};

/* Was the option (by name, "--mode") on the command line? */
bool cli_given(const struct cli *c, const char *name);

struct board_profile;
/* Fills what the command line did not give from a board profile. */
void cli_apply_board(struct cli *c, const struct board_profile *b);

/* Fills c from argv. Returns 0, or FAUST_EXIT_USAGE after printing why. */
int cli_parse(struct cli *c, int argc, char **argv);
void cli_usage(FILE *out, uint32_t command);

#endif
