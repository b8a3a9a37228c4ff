/* cli.h: faust's command line: the command, its options, and --help.
 *
 * The options are the rows of the settings table (settings.h): cli_parse
 * fills struct cli from their defaults, then from argv; a board profile
 * (board.h) fills in what argv did not give; cli_finish checks the result.
 * A usage error prints one line and returns FAUST_EXIT_USAGE (2).
 * Does not: act on the options (main.c), or print help (help.c).
 */
#ifndef FAUST_CLI_H
#define FAUST_CLI_H

#include "renderer.h"
#include "settings.h"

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
	X(SETTINGS, "settings", "print the settings in effect (defaults, board, command line) as board.conf lines") \
	X(HELP, "help", "the commands and exit codes; 'faust help COMMAND' lists a command's options")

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
	const char *compare;    /* render --compare MODES: side by side (compare.h) */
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
	const char *display_mode; /* NULL: the preferred mode */
	bool wait_display;      /* run: no display yet is no error: wait for one */
	uint32_t duration_s;
	uint32_t fps_cap;
	uint32_t stats_every_s;
	bool fixed_time;
	uint32_t soak;          /* run: N frames, then the memory counters; fails if they grew */
	bool hold;
	/* >>accuracy: reference and sweep (accuracy.h, reference.h) */
	uint32_t ref_frame;     /* reference --frame K */
	const char *ref;        /* accuracy --ref F.pfm */
	const char *lag;        /* accuracy --lag SCENE: the lag scenario (lag.h) instead of the sweep */
	uint32_t lag_change;    /* accuracy --lag-change K: the frame of the abrupt change; 0: continuous */
	const char *acc_spp, *acc_bounces, *acc_nee, *acc_mode; /* comma lists */
	const char *acc_iterations, *acc_atrous_kernel, *acc_history_tap, *acc_color_alpha, *acc_split;
	const char *acc_moments_alpha, *acc_sigma_l, *acc_firefly, *acc_lvar, *acc_taa_gamma;
	const char *acc_pixel_filter, *acc_taa; /* accuracy: lists of --pixel-filter and --taa values */
	const char *acc_gradients; /* accuracy: list of --temporal-gradients values */
	uint32_t bench_rounds;  /* bench --rounds R: alternating rounds of every mode */
	uint32_t acc_seeds;     /* accuracy --seeds K: independent runs per configuration */
	uint32_t acc_ref_spp;   /* accuracy --ref-spp N: the rendered reference's samples per pixel */
	uint32_t acc_ref_bounces; /* accuracy --ref-bounces N; 0: max(32, the sweep's) */
	bool acc_timing;        /* accuracy --timing: time the grid in --rounds rounds, no errors */
	const char *acc_times;  /* accuracy --times F.json: GPU ms from a --timing run */
	const char *acc_errors; /* accuracy --errors F.json: the errors of an earlier sweep */
	uint32_t acc_cost;      /* accuracy --cost gpu|cpu (enum accuracy_cost) */
	/* help: faust help [COMMAND], --man, --board-keys; --version */
	uint32_t help_command;  /* CLI_CMD_COUNT: none named */
	bool man, board_keys, version;
	const char *board_name; /* board key name: shown in logs */
	const char *board_path; /* the board file read, for messages; NULL: none */
	int32_t origin[SETTINGS_MAX]; /* per settings row: SETTING_DEFAULT, SETTING_CLI or a board line */
	struct render_options render;
};

/* Was the option (by name, "--mode") on the command line? */
bool cli_given(const struct cli *c, const char *name);

/* Fills c from the defaults, then argv. Returns 0, or FAUST_EXIT_USAGE
 * after printing why. */
int cli_parse(struct cli *c, int argc, char **argv);
/* After the board: checks between settings and derives the rest (the
 * device budget in bytes, the command's frame count). Returns 0,
 * FAUST_EXIT_USAGE or FAUST_EXIT_INPUT (a board's value). */
int cli_finish(struct cli *c);
const char *cli_command_name(uint32_t command);
const char *cli_command_text(uint32_t command);

#endif
