/* settings.c: the settings table, and reading and writing its values (see settings.h). */
#include "settings.h"

#include "accel.h"
#include "accuracy.h"
#include "bench.h"
#include "cli.h"
#include "err.h"
#include "gbuffer.h"
#include "kms_select.h"
#include "mem.h"
#include "present.h"
#include "reference.h"
#include "shared.h"
#include "svgf.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CMD(id) (1u << CLI_CMD_##id)
#define RENDERING (CMD(RENDER) | CMD(BENCH) | CMD(RUN))
#define PLANNING (RENDERING | CMD(MEMREPORT)) /* settings that change the memory plan */
#define REFACC (CMD(REFERENCE) | CMD(ACCURACY))
#define ALL (~0u)
#define OFF(field) offsetof(struct cli, field)
#define XSTR(x) #x
#define STR(x) XSTR(x)

/* enum values in the order of the enums they index */
static const char *const mode_names[] = {"raw", "temporal", "svgf", NULL};              /* enum svgf_mode */
static const char *const gbuffer_names[] = {"raster", "trace", NULL};                   /* enum gbuffer_source */
static const char *const tlas_names[] = {"auto", "refit", "rebuild", NULL};             /* enum accel_tlas_update */
static const char *const present_names[] = {"auto", "kms", "vk-display", "headless", NULL}; /* enum present_backend */
static const char *const route_names[] = {"auto", "copy", "import", NULL};              /* enum present_route */
static const char *const tracer_names[] = {"auto", "pipeline", "compute", "both", NULL}; /* enum gpu_tracer */
static const char *const cost_names[] = {"gpu", "cpu", NULL};                             /* enum accuracy_cost */
/* the ones other modules print too (settings.h) */
const char *const settings_pixel_filter_names[] = {
	[PIXEL_FILTER_BOX] = "box", [PIXEL_FILTER_GAUSSIAN] = "gaussian", [PIXEL_FILTER_NONE] = "none", NULL};
const char *const settings_taa_names[] = {[TAA_AUTO] = "auto", [TAA_ON] = "on", [TAA_OFF] = "off", NULL};
const char *const settings_sigma_l_variance_names[] = {[SIGMA_L_BOTH] = "both", [SIGMA_L_CENTRE] = "centre", NULL};
const char *const settings_atrous_kernel_names[] = {[SVGF_KERNEL_AUTO] = "auto", [SVGF_KERNEL_5X5] = "5x5",
						    [SVGF_KERNEL_3X3] = "3x3", [SVGF_KERNEL_3X3_ONCE] = "3x3-once",
						    [SVGF_KERNEL_ALL] = "all", NULL};
_Static_assert(ACCURACY_COST_CPU == 1 && SVGF_MODE_SVGF == 2 && GBUFFER_TRACE == 1 && ACCEL_TLAS_REBUILD == 2 && PRESENT_HEADLESS == 3 &&
		       PRESENT_ROUTE_IMPORT == 2 && GPU_TRACER_BOTH == 3,
	       "the name lists follow their enums");

/* Rows with a key are what a board profile may set (board/README.md's
 * table is generated from them: make docs). Order: the docs' order. */
static const struct setting rows[] = {
	/* >>board: only in board.conf */
	{.key = "name", .type = SETTING_WORD, .offset = OFF(board_name), .max = 63, .def = "default",
	 .help = "the profile's name, shown in the logs"},
	/* >>scene and path tracer */
	{"--scene", "scene", SETTING_SCENE, OFF(scene), PLANNING | CMD(INFO) | REFACC, .none = "builtin:cornell",
	 .def = "builtin:cornell", .arg = "FILE", .help = "scene file (docs/scene-format.md), or the built-in Cornell box"},
	{"--size", "size", SETTING_SIZE, OFF(render.width), PLANNING | CMD(SELFTEST) | REFACC, 1, 16384, .def = "320x240",
	 .alt_commands = CMD(SELFTEST), .alt_def = "64x48", .arg = "WxH", .help = "internal (render) resolution; scaled to the display"},
	{"--frames", NULL, SETTING_U32, OFF(frames), RENDERING | CMD(ACCURACY), 1, 100000000, .arg = "N",
	 .help = "frames to render (render: 1, or 16 with --compare; bench: 30; run: until signalled)"},
	/* >>kiosk defaults: run's spp, bounces, nee and mode (kiosk_def) are the
	 * accuracy sweep's pick at the default size within pc-lavapipe's 40 ms
	 * (docs/accuracy.md, Defaults); every other command keeps the
	 * reference renderer's (raw, no NEE, 4 spp, 32 bounces) */
	{"--spp", "spp", SETTING_U32, OFF(render.spp), RENDERING | CMD(SELFTEST) | CMD(REFERENCE), 1, 65536,
	 .def = STR(PT_DEFAULT_SPP), .kiosk_def = "1", .arg = "N", .help = "samples per pixel per frame"},
	{"--bounces", "bounces", SETTING_U32, OFF(render.bounces), RENDERING | CMD(SELFTEST) | CMD(REFERENCE), 0,
	 PT_MAX_BOUNCES, .def = STR(PT_DEFAULT_BOUNCES), .alt_commands = CMD(SELFTEST), .alt_def = "8", .kiosk_def = "1",
	 .arg = "N",
	 .help = "bounces after the primary hit"},
	{"--nee", "nee", SETTING_FLAG, OFF(render.nee), PLANNING | CMD(SELFTEST) | CMD(REFERENCE), .kiosk_def = "yes",
	 .help = "next event estimation: light sampling of the emitters, with MIS"},
	{"--russian-roulette", "russian_roulette", SETTING_FLAG, OFF(render.russian_roulette), RENDERING | REFACC,
	 .help = "end paths randomly after 3 bounces (unbiased)"},
	{"--seed", "seed", SETTING_U32, OFF(render.seed), RENDERING | REFACC, 0, UINT32_MAX, .def = "0", .arg = "N",
	 .help = "random seed"},
	{"--exposure", "exposure", SETTING_FLOAT, OFF(render.exposure), RENDERING, -64, 64, .def = "0", .arg = "STOPS",
	 .help = "exposure before the tonemap, in stops"},
	{"--accumulate", NULL, SETTING_FLAG, OFF(render.accumulate), PLANNING,
	 .help = "average all frames (compensated sums)"},
	{"--general", NULL, SETTING_FLAG, OFF(render.force_general), RENDERING,
	 .help = "build the general pipeline variant, not the scene's"},
	{"--tlas", "tlas", SETTING_ENUM, OFF(render.tlas_update), PLANNING, .names = tlas_names, .def = "auto",
	 .arg = "MODE", .help = "TLAS update for moving scenes (auto: rebuild few instances, refit many)"},
	{"--tracer", "tracer", SETTING_ENUM, OFF(render.tracer), PLANNING | CMD(SELFTEST) | REFACC, .names = tracer_names,
	 .def = "auto", .arg = "TRACER",
	 .help = "ray tracing pipeline, or compute shaders over faust's BVH (auto: compute on CPUs and without ray tracing; bench: both)"},
	/* >>SVGF */
	{"--mode", "mode", SETTING_ENUM, OFF(render.mode), PLANNING, .names = mode_names, .def = "raw",
	 .kiosk_def = "temporal", .arg = "MODE",
	 .help = "denoising: none, temporal accumulation, or SVGF"},
	{"--gbuffer", "gbuffer", SETTING_ENUM, OFF(render.gbuffer), PLANNING, .names = gbuffer_names, .def = "trace",
	 .arg = "SOURCE", .help = "SVGF G-buffer: a raster pass, or the path tracer's primary hits"},
	{"--iterations", "iterations", SETTING_U32, OFF(render.iterations), PLANNING, 0, SV_MAX_ITERATIONS,
	 .none = "auto", .none_u32 = SVGF_ITERATIONS_AUTO, .def = "auto", .arg = "auto|N",
	 .help = "SVGF a-trous iterations (auto: " STR(SVGF_ITERATIONS_CPU) " on CPUs, " STR(SVGF_ITERATIONS_GPU) " on GPUs)"},
	{"--atrous-kernel", "atrous_kernel", SETTING_ENUM, OFF(render.atrous_kernel), PLANNING, .names = settings_atrous_kernel_names,
	 .def = "auto", .arg = "KERNEL",
	 .help = "SVGF a-trous taps: 5x5 (the paper's), 3x3, 3x3-once (variance prefilter at step 1 only) (auto: 3x3-once on CPUs, 5x5 on GPUs; bench: all, side by side)"},
	{"--history-tap", "history_tap", SETTING_U32, OFF(render.history_tap), PLANNING, 0, SV_MAX_ITERATIONS,
	 .def = "0", .arg = "K",
	 .help = "colour history after a-trous iteration K (at most the iterations; 0: unfiltered)"},
	{"--color-alpha", "color_alpha", SETTING_FLOAT, OFF(render.color_alpha), PLANNING, 0, 1, .def = "0.2",
	 .arg = "A", .help = "temporal colour blend weight of the new frame"},
	{"--moments-alpha", "moments_alpha", SETTING_FLOAT, OFF(render.moments_alpha), PLANNING, 0, 1, .def = "0.2",
	 .arg = "A", .help = "temporal moments blend weight of the new frame"},
	{"--sigma-z", "sigma_z", SETTING_FLOAT, OFF(render.sigma_z), RENDERING, 0, 1e6, true, .def = "1", .arg = "S",
	 .help = "SVGF depth edge-stopping scale"},
	{"--sigma-n", "sigma_n", SETTING_FLOAT, OFF(render.sigma_n), RENDERING, 1, 1e6, .def = "128", .arg = "S",
	 .help = "SVGF normal edge-stopping exponent"},
	{"--sigma-l", "sigma_l", SETTING_FLOAT, OFF(render.sigma_l), RENDERING, 0, 1e6, true, .def = "4", .arg = "S",
	 .help = "SVGF luminance edge-stopping scale"},
	{"--sigma-l-variance", "sigma_l_variance", SETTING_ENUM, OFF(render.sigma_l_variance), RENDERING,
	 .names = settings_sigma_l_variance_names, .def = "both", .arg = "both|centre",
	 .help = "svgf: the luminance scale from the mean variance of a tap's two ends, or the centre's alone (the paper's; darker)"},
	{"--firefly-clamp", "firefly_clamp", SETTING_FLOAT, OFF(render.firefly_k), RENDERING, 1, 1e6,
	 .def = "32", .arg = "K",
	 .help = "temporal/svgf: a sample above K times its brightest neighbour is scaled down to that (1e6: in effect off)"},
	{"--split-lighting", "split_lighting", SETTING_FLAG, OFF(render.split_lighting), PLANNING,
	 .help = "temporal/svgf: filter direct and indirect light apart (raw: no effect)"},
	{"--temporal-gradients", "temporal_gradients", SETTING_FLAG, OFF(render.temporal_gradients), PLANNING,
	 .help = "temporal/svgf: A-SVGF temporal gradients, the history let go where shading changed (raw: no effect)"},
	/* >>antialiasing (README, Antialiasing) */
	{"--pixel-filter", "pixel_filter", SETTING_ENUM, OFF(render.pixel_filter), PLANNING | CMD(REFERENCE),
	 .names = settings_pixel_filter_names, .def = "box", .arg = "FILTER",
	 .help = "primary rays through the pixel: box (uniform), gaussian (sigma 0.5 px, cut at 1.5), none (its centre)"},
	{"--taa", "taa", SETTING_ENUM, OFF(render.taa), PLANNING, .names = settings_taa_names, .def = "auto",
	 .arg = "on|off", .help = "temporal antialiasing after SVGF (auto: on in temporal and svgf modes, unless --pixel-filter none)"},
	{"--taa-gamma", "taa_gamma", SETTING_FLOAT, OFF(render.taa_gamma), RENDERING, 0.25, 100, .def = "2",
	 .arg = "G", .help = "TAA clips its history to this frame's 3x3 mean +- G standard deviations"},
	/* >>output */
	{"--out", NULL, SETTING_STRING, OFF(out), CMD(RENDER) | REFACC, .def = "faust.png", .arg = "PATH",
	 .help = "output .png or .pfm; a %d writes every frame"},
	{"--view", NULL, SETTING_STRING, OFF(view), CMD(RENDER), .arg = "NAME",
	 .help = "write an SVGF buffer instead: motion|depth|normal|id|albedo|variance|history|iteration:K|taa"},
	{"--dump", NULL, SETTING_STRING, OFF(dump_dir), CMD(RENDER), .arg = "DIR",
	 .help = "write every SVGF input and output of each frame as PFM, listed in DIR/index.json"},
	{"--compare", NULL, SETTING_STRING, OFF(compare), CMD(RENDER), .arg = "MODES",
	 .help = "render each mode of a list (raw,temporal,svgf) with the same settings, side by side, labelled (frames: 16)"},
	{"--memory-report", NULL, SETTING_FLAG, OFF(memory_report), CMD(RENDER),
	 .help = "print the memory report of the allocated plan after rendering"},
	{"--rounds", NULL, SETTING_U32, OFF(bench_rounds), CMD(BENCH) | CMD(ACCURACY), 3, BENCH_MAX_ROUNDS,
	 .def = STR(BENCH_DEFAULT_ROUNDS), .arg = "R",
	 .help = "alternating rounds: a block of every mode's frames in turn, R times (bench: --frames split over them; accuracy --timing: --frames each)"},
	{"--json", NULL, SETTING_FLAG, OFF(json), CMD(MEMREPORT) | CMD(RENDER) | CMD(BENCH) | CMD(SELFTEST),
	 .help = "JSON output (memory report, bench table)"},
	{"--sizes", NULL, SETTING_STRING, OFF(sizes), CMD(MEMREPORT), .arg = "WxH,WxH,...",
	 .help = "also plan these sizes: table of totals, largest that fits"},
	{"--svg", NULL, SETTING_STRING, OFF(svg), CMD(MEMREPORT), .arg = "FILE",
	 .help = "write a bar chart of bytes per pass (one bar per --sizes entry)"},
	{"--readback", NULL, SETTING_FLAG, OFF(memreport_readback), CMD(MEMREPORT),
	 .help = "plan as render, selftest, reference and accuracy do: with the readback buffers (default: as run)"},
	/* >>device and memory */
	{"--device", "device", SETTING_STRING, OFF(device), PLANNING | CMD(SELFTEST) | REFACC, .max = 63, .none = "auto",
	 .def = "auto", .arg = "NAME|INDEX", .help = "Vulkan device: an index or a name substring (auto: a GPU, else lavapipe)"},
	{"--validate", NULL, SETTING_FLAG, OFF(validate), PLANNING | CMD(SELFTEST) | REFACC,
	 .help = "VK_LAYER_KHRONOS_validation on; any error exits 8 (also FAUST_VALIDATE=1)"},
	{"--arena-mib", "arena_mib", SETTING_U32, OFF(arena_mib), ALL, MEM_MIN_MIB, 1u << 20, .none = "plan",
	 .def = "plan", .arg = "plan|N", .help = "host memory, MiB (plan: what the plan needs, with a margin; memreport prints it)"},
	{"--budget-mib", "device_budget_mib", SETTING_U32, OFF(budget_mib), PLANNING | CMD(SELFTEST), 0, 1u << 24,
	 .def = "0", .arg = "N", .help = "device memory budget, MiB: refuse plans above it (0: none)"},
	{"--board", NULL, SETTING_STRING, OFF(board), PLANNING | CMD(SELFTEST) | CMD(SETTINGS), .arg = "NAME|PATH",
	 .help = "board profile (NAME/board.conf, see board/README.md); options given here override it"},
	/* >>run: the kiosk */
	{"--present", "present", SETTING_ENUM, OFF(present), CMD(RUN), .names = present_names, .def = "auto",
	 .arg = "BACKEND", .help = "where frames go (auto: vk-display where the driver lists a display, else kms)"},
	{"--present-route", "present_route", SETTING_ENUM, OFF(present_route), CMD(RUN), .names = route_names,
	 .def = "auto", .arg = "ROUTE", .help = "kms: copy through the CPU, or import the scanout dma-buf (auto: import where PRIME works)"},
	{"--card", "card", SETTING_STRING, OFF(card), CMD(RUN), .none = "auto", .def = "auto", .arg = "PATH",
	 .help = "DRM card (auto: the first with a connected display)"},
	{"--connector", "connector", SETTING_WORD, OFF(connector), CMD(RUN), .max = 31, .none = "auto", .def = "auto",
	 .arg = "NAME", .help = "display connector, e.g. HDMI-A-1 (auto: the first connected)"},
	{"--display-mode", "display_mode", SETTING_DISPLAY_MODE, OFF(display_mode), CMD(RUN), .max = 1000,
	 .none = "preferred", .def = "preferred", .arg = "WxH[@Hz]", .help = "display mode (preferred: the display's own)"},
	{"--wait-display", "wait_display", SETTING_FLAG, OFF(wait_display), CMD(RUN),
	 .help = "no display yet: wait for one (retrying with a bounded backoff), do not exit 7"},
	{"--fps-cap", "fps_cap", SETTING_U32, OFF(fps_cap), CMD(RUN), 0, 1000, .def = "0", .arg = "N",
	 .help = "at most N frames a second (0: the display's pace)"},
	{"--stats-every", "stats_every", SETTING_U32, OFF(stats_every_s), CMD(RUN), 1, 3600, .def = "5", .arg = "S",
	 .help = "seconds between stats lines on stderr"},
	{"--duration", NULL, SETTING_U32, OFF(duration_s), CMD(RUN), 1, 1u << 30, .arg = "S", .help = "stop after S seconds"},
	{"--fixed-time", NULL, SETTING_FLAG, OFF(fixed_time), CMD(RUN),
	 .help = "time = frame x time step, not the clock (tests)"},
	{"--soak", NULL, SETTING_U32, OFF(soak), CMD(RUN), 11, 100000000, .arg = "N",
	 .help = "run N frames, print the memory counters at frame 10 and at the end; exit 1 if any grew"},
	{"--hold", NULL, SETTING_FLAG, OFF(hold), CMD(RUN), .help = "after the last frame keep it on screen until signalled"},
	/* >>accuracy: the same names as lists for the sweep (the parser picks the row for the command) */
	{"--frame", NULL, SETTING_U32, OFF(ref_frame), CMD(REFERENCE), 0, 100000000, .def = "0", .arg = "K",
	 .help = "the frame whose time the reference shows"},
	{"--ref", NULL, SETTING_STRING, OFF(ref), CMD(ACCURACY), .arg = "F.pfm",
	 .help = "reference image (default: render one, 1024 spp, cached in --out)"},
	{"--lag", NULL, SETTING_STRING, OFF(lag), CMD(ACCURACY), .arg = "SCENE",
	 .help = "the lag scenario on SCENE (svgf with and without --temporal-gradients; docs/accuracy.md) instead of the sweep"},
	{"--lag-change", NULL, SETTING_U32, OFF(lag_change), CMD(ACCURACY), 0, 100000000, .def = "0", .arg = "K",
	 .help = "--lag: the frame of the abrupt change (0: continuous, e.g. the showcase's moving light)"},
	{"--spp", NULL, SETTING_STRING, OFF(acc_spp), CMD(ACCURACY), .def = "1,4", .arg = "LIST",
	 .help = "samples per pixel per frame, comma list"},
	{"--bounces", NULL, SETTING_STRING, OFF(acc_bounces), CMD(ACCURACY), .def = "4", .arg = "LIST", .help = "bounces"},
	{"--nee", NULL, SETTING_STRING, OFF(acc_nee), CMD(ACCURACY), .def = "0,1", .arg = "LIST", .help = "0 and/or 1"},
	{"--mode", NULL, SETTING_STRING, OFF(acc_mode), CMD(ACCURACY), .def = "raw,svgf", .arg = "LIST",
	 .help = "raw, temporal, svgf"},
	{"--iterations", NULL, SETTING_STRING, OFF(acc_iterations), CMD(ACCURACY), .def = "5", .arg = "LIST",
	 .help = "a-trous iterations, svgf only"},
	{"--atrous-kernel", NULL, SETTING_STRING, OFF(acc_atrous_kernel), CMD(ACCURACY), .def = "auto", .arg = "LIST",
	 .help = "a-trous kernels, svgf only (auto: the device's)"},
	{"--history-tap", NULL, SETTING_STRING, OFF(acc_history_tap), CMD(ACCURACY), .def = "0", .arg = "LIST",
	 .help = "svgf history tap"},
	{"--color-alpha", NULL, SETTING_STRING, OFF(acc_color_alpha), CMD(ACCURACY), .def = "0.2", .arg = "LIST",
	 .help = "temporal colour blend weight"},
	{"--moments-alpha", NULL, SETTING_STRING, OFF(acc_moments_alpha), CMD(ACCURACY), .def = "0.2", .arg = "LIST",
	 .help = "temporal moments blend weight"},
	{"--sigma-l", NULL, SETTING_STRING, OFF(acc_sigma_l), CMD(ACCURACY), .def = "4", .arg = "LIST",
	 .help = "svgf luminance edge-stopping scale"},
	{"--sigma-l-variance", NULL, SETTING_STRING, OFF(acc_lvar), CMD(ACCURACY), .def = "both", .arg = "LIST",
	 .help = "svgf luminance scale: both, centre"},
	{"--taa-gamma", NULL, SETTING_STRING, OFF(acc_taa_gamma), CMD(ACCURACY), .def = "2", .arg = "LIST",
	 .help = "TAA clip gamma"},
	{"--firefly-clamp", NULL, SETTING_STRING, OFF(acc_firefly), CMD(ACCURACY), .def = "32",
	 .arg = "LIST", .help = "temporal/svgf firefly clamp K"},
	{"--split-lighting", NULL, SETTING_STRING, OFF(acc_split), CMD(ACCURACY), .def = "0,1", .arg = "LIST",
	 .help = "0 and/or 1, temporal and svgf only"},
	{"--temporal-gradients", NULL, SETTING_STRING, OFF(acc_gradients), CMD(ACCURACY), .def = "0", .arg = "LIST",
	 .help = "0 and/or 1, temporal and svgf only (the sweep's view is still: --lag measures what they are for)"},
	{"--pixel-filter", NULL, SETTING_STRING, OFF(acc_pixel_filter), CMD(ACCURACY), .def = "box", .arg = "LIST",
	 .help = "box, gaussian, none (the reference is box-filtered)"},
	{"--seeds", NULL, SETTING_U32, OFF(acc_seeds), CMD(ACCURACY), 2, 1000, .def = STR(ACCURACY_DEFAULT_SEEDS),
	 .arg = "K", .help = "independent seeds per configuration: means and 95% intervals over them"},
	{"--ref-spp", NULL, SETTING_U32, OFF(acc_ref_spp), CMD(ACCURACY), 64, 1u << 20,
	 .def = "1024", .arg = "N", .help = "samples per pixel of the reference the sweep renders"},
	{"--ref-bounces", NULL, SETTING_U32, OFF(acc_ref_bounces), CMD(ACCURACY), 0, PT_MAX_BOUNCES, .def = "0",
	 .arg = "N", .help = "bounces of the reference the sweep renders (0: max(32, the sweep's))"},
	{"--taa", NULL, SETTING_STRING, OFF(acc_taa), CMD(ACCURACY), .def = "on", .arg = "LIST",
	 .help = "on and/or off, temporal and svgf only"},
	{"--timing", NULL, SETTING_FLAG, OFF(acc_timing), CMD(ACCURACY),
	 .help = "time the grid alone, in --rounds alternating rounds (no reference, no errors): DIR/timing.csv, for --times"},
	{"--times", NULL, SETTING_STRING, OFF(acc_times), CMD(ACCURACY), .arg = "F.json",
	 .help = "GPU ms and their 95% intervals from a --timing run of the same grid (DIR/timing.json), not from the sweep's own frames"},
	{"--cost", NULL, SETTING_ENUM, OFF(acc_cost), CMD(ACCURACY), .names = cost_names, .def = "gpu", .arg = "COST",
	 .help = "the time the front weighs: the GPU timestamps, or (with --times) --timing's process CPU time a frame (lavapipe's work, steadier on a shared machine)"},
	{"--errors", NULL, SETTING_STRING, OFF(acc_errors), CMD(ACCURACY), .arg = "F.json",
	 .help = "the errors from an earlier sweep's accuracy.json of the same grid, frames and seeds, not rendered again (with --times: new times, old errors)"},
	/* >>help */
	{"--man", NULL, SETTING_FLAG, OFF(man), CMD(HELP), .help = "the manual page faust(1), as roff, from this table"},
	{"--board-keys", NULL, SETTING_FLAG, OFF(board_keys), CMD(HELP),
	 .help = "board/README.md's key table, as Markdown, from this table"},
	{"--version", NULL, SETTING_FLAG, OFF(version), ALL, .help = "print the version and exit"},
	{"--help", NULL, SETTING_FLAG, OFF(help), ALL, .help = "help for the command (also -h)"},
};
_Static_assert(REFERENCE_DEFAULT_SPP == 1024, "--ref-spp's default is the reference's");
_Static_assert((int)SV_FIREFLY_K == 32 && (int)TAA_GAMMA == 2, "--firefly-clamp's and --taa-gamma's defaults");
_Static_assert(ARRAY_SIZE(rows) <= SETTINGS_MAX, "struct cli keeps an origin per row");

uint32_t
settings_count(void)
{
	return (uint32_t)ARRAY_SIZE(rows);
}

const struct setting *
settings_at(uint32_t i)
{
	return i < ARRAY_SIZE(rows) ? &rows[i] : NULL;
}

uint32_t
settings_index(const struct setting *s)
{
	return (uint32_t)(s - rows);
}

bool
settings_applies(const struct setting *s, uint32_t command)
{
	if (command == CLI_CMD_SETTINGS && s->key)
		return true;
	return command < 32 && (s->commands & (1u << command)) != 0;
}

const struct setting *
settings_find_option(const char *name, size_t len, uint32_t command)
{
	const struct setting *any = NULL;
	for (size_t i = 0; i < ARRAY_SIZE(rows); i++) {
		const char *o = rows[i].option;
		if (!o || strlen(o) != len || strncmp(o, name, len) != 0)
			continue;
		if (settings_applies(&rows[i], command))
			return &rows[i];
		if (!any)
			any = &rows[i];
	}
	return any;
}

const struct setting *
settings_find_key(const char *key)
{
	for (size_t i = 0; i < ARRAY_SIZE(rows); i++)
		if (rows[i].key && strcmp(rows[i].key, key) == 0)
			return &rows[i];
	return NULL;
}

bool
settings_is_kiosk(uint32_t command)
{
	return command == CLI_CMD_RUN || command == CLI_CMD_SETTINGS;
}

const char *
settings_default(const struct setting *s, uint32_t command)
{
	if (s->kiosk_def && settings_is_kiosk(command))
		return s->kiosk_def;
	if (s->alt_def && command < 32 && (s->alt_commands & (1u << command)))
		return s->alt_def;
	return s->def;
}

static void *
field(struct cli *c, const struct setting *s)
{
	return (uint8_t *)c + s->offset;
}

static const void *
cfield(const struct cli *c, const struct setting *s)
{
	return (const uint8_t *)c + s->offset;
}

static size_t
field_size(const struct setting *s)
{
	switch (s->type) {
	case SETTING_FLAG: return sizeof(bool);
	case SETTING_U32:
	case SETTING_ENUM: return sizeof(uint32_t);
	case SETTING_FLOAT: return sizeof(float);
	case SETTING_SIZE: return 2 * sizeof(uint32_t);
	case SETTING_STRING:
	case SETTING_WORD:
	case SETTING_DISPLAY_MODE:
	case SETTING_SCENE: return sizeof(const char *);
	}
	return 0;
}

void
settings_copy(const struct setting *s, struct cli *dst, const struct cli *src)
{
	memcpy(field(dst, s), cfield(src, s), field_size(s));
}

void
settings_defaults(struct cli *c, uint32_t command)
{
	char err[256];
	for (size_t i = 0; i < ARRAY_SIZE(rows); i++) {
		const struct setting *s = &rows[i];
		memset(field(c, s), 0, field_size(s));
		const char *d = settings_default(s, command);
		/* the defaults are static text; a bad one is caught by test_settings */
		if (d && settings_parse(s, d, c, NULL, err, sizeof(err)) != 0)
			fprintf(stderr, "faust: default of %s: %s\n", s->option ? s->option : s->key, err);
		c->origin[i] = SETTING_DEFAULT;
	}
}

/* >>values */

static int
parse_whole(const char *s, unsigned long long *out)
{
	if (s[0] < '0' || s[0] > '9')
		return -1;
	char *end;
	errno = 0;
	unsigned long long v = strtoull(s, &end, 10);
	if (errno || *end)
		return -1;
	*out = v;
	return 0;
}

static int
parse_wxh(const char *s, unsigned long long *w, unsigned long long *h)
{
	char buf[64];
	size_t n = strlen(s);
	const char *x = strchr(s, 'x');
	if (!x || n >= sizeof(buf))
		return -1;
	memcpy(buf, s, n + 1);
	buf[x - s] = '\0';
	return parse_whole(buf, w) || parse_whole(buf + (x - s) + 1, h) ? -1 : 0;
}

static int
is_word(const char *s)
{
	for (const char *c = s; *c; c++) {
		int ok = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') || *c == '.' ||
			 *c == '_' || *c == '-';
		if (!ok)
			return 0;
	}
	return 1;
}

static int __attribute__((format(printf, 3, 4)))
fail(char *err, size_t cap, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err, cap, fmt, ap);
	va_end(ap);
	return -1;
}

void
settings_values(const struct setting *s, char *buf, size_t cap)
{
	switch (s->type) {
	case SETTING_FLAG:
		snprintf(buf, cap, "yes, no");
		return;
	case SETTING_U32:
		snprintf(buf, cap, "%s%s%.0f..%.0f", s->none ? s->none : "", s->none ? ", or " : "", s->min, s->max);
		return;
	case SETTING_FLOAT:
		snprintf(buf, cap, "%s%g, %g]", s->min_open ? "(" : "[", s->min, s->max);
		return;
	case SETTING_SIZE:
		snprintf(buf, cap, "WxH, each side in %.0f..%.0f", s->min, s->max);
		return;
	case SETTING_ENUM: {
		size_t used = 0;
		buf[0] = '\0';
		for (uint32_t i = 0; s->names[i]; i++) {
			int n = snprintf(buf + used, cap - used, "%s%s", i ? ", " : "", s->names[i]);
			if (n < 0 || (size_t)n >= cap - used)
				return;
			used += (size_t)n;
		}
		return;
	}
	case SETTING_DISPLAY_MODE:
		snprintf(buf, cap, "%s, WxH or WxH@Hz (Hz 1..%.0f)", s->none, s->max);
		return;
	case SETTING_SCENE:
		snprintf(buf, cap, "a path, or %s", s->none);
		return;
	case SETTING_WORD:
		snprintf(buf, cap, "%s%sletters, digits, '.', '_', '-' (at most %.0f)", s->none ? s->none : "",
			 s->none ? ", or " : "", s->max);
		return;
	case SETTING_STRING:
		if (s->max > 0)
			snprintf(buf, cap, "%s%stext (at most %.0f characters)", s->none ? s->none : "", s->none ? ", or " : "",
				 s->max);
		else
			snprintf(buf, cap, "%s%stext", s->none ? s->none : "", s->none ? ", or " : "");
		return;
	}
}

static int
set_string(const struct setting *s, const char *text, struct cli *c, arena *a)
{
	const char **dst = field(c, s);
	if (s->none && strcmp(text, s->none) == 0)
		*dst = NULL;
	else
		*dst = a ? arena_strndup(a, text, strlen(text)) : text;
	return 0;
}

int
settings_parse(const struct setting *s, const char *text, struct cli *c, arena *a, char *err, size_t cap)
{
	char vals[160];
	settings_values(s, vals, sizeof(vals));
	switch (s->type) {
	case SETTING_FLAG:
		if (strcmp(text, "yes") != 0 && strcmp(text, "no") != 0)
			return fail(err, cap, "'%s' is not one of yes, no", text);
		*(bool *)field(c, s) = strcmp(text, "yes") == 0;
		return 0;
	case SETTING_U32: {
		unsigned long long v;
		if (s->none && strcmp(text, s->none) == 0) {
			*(uint32_t *)field(c, s) = s->none_u32;
			return 0;
		}
		if (parse_whole(text, &v) || (double)v < s->min || (double)v > s->max)
			return fail(err, cap, "'%s' is not a whole number in %s", text, vals);
		*(uint32_t *)field(c, s) = (uint32_t)v;
		return 0;
	}
	case SETTING_FLOAT: {
		char *end;
		errno = 0;
		double d = strtod(text, &end);
		bool bad = errno || *end || !text[0] || !isfinite(d);
		if (bad || d < s->min || d > s->max || (s->min_open && d == s->min))
			return fail(err, cap, "'%s' is not a number in %s", text, vals);
		*(float *)field(c, s) = (float)d;
		return 0;
	}
	case SETTING_SIZE: {
		unsigned long long w, h;
		if (parse_wxh(text, &w, &h) || (double)w < s->min || (double)h < s->min || (double)w > s->max ||
		    (double)h > s->max)
			return fail(err, cap, "'%s' is not %s", text, vals);
		uint32_t *dst = field(c, s); /* width, then height: adjacent in render_options */
		dst[0] = (uint32_t)w;
		dst[1] = (uint32_t)h;
		return 0;
	}
	case SETTING_ENUM:
		for (uint32_t i = 0; s->names[i]; i++)
			if (strcmp(text, s->names[i]) == 0) {
				*(uint32_t *)field(c, s) = i;
				return 0;
			}
		return fail(err, cap, "'%s' is not one of %s", text, vals);
	case SETTING_DISPLAY_MODE: {
		uint32_t w = 0, h = 0, hz = 0;
		if (strcmp(text, s->none) != 0 &&
		    (kms_parse_mode(text, &w, &h, &hz) != 0 || w == 0 || h == 0 || w > 16384 || h > 16384 ||
		     (strchr(text, '@') && (hz == 0 || hz > s->max))))
			return fail(err, cap, "'%s' is not %s", text, vals);
		return set_string(s, text, c, a);
	}
	case SETTING_SCENE:
		if (strncmp(text, "builtin:", 8) == 0 && strcmp(text, s->none) != 0)
			return fail(err, cap, "'%s' is no built-in scene (there is %s)", text, s->none);
		return set_string(s, text, c, a);
	case SETTING_WORD:
	case SETTING_STRING:
		if (s->type == SETTING_WORD && !is_word(text))
			return fail(err, cap, "'%s' may only hold letters, digits, '.', '_' and '-'", text);
		if (s->max > 0 && (double)strlen(text) > s->max)
			return fail(err, cap, "'%s' is too long (at most %.0f characters)", text, s->max);
		return set_string(s, text, c, a);
	}
	return fail(err, cap, "unknown setting type");
}

void
settings_format(const struct setting *s, const struct cli *c, char *buf, size_t cap)
{
	const void *f = cfield(c, s);
	switch (s->type) {
	case SETTING_FLAG: snprintf(buf, cap, "%s", *(const bool *)f ? "yes" : "no"); return;
	case SETTING_U32:
		if (s->none && *(const uint32_t *)f == s->none_u32)
			snprintf(buf, cap, "%s", s->none);
		else
			snprintf(buf, cap, "%u", *(const uint32_t *)f);
		return;
	case SETTING_FLOAT: snprintf(buf, cap, "%g", (double)*(const float *)f); return;
	case SETTING_SIZE: {
		const uint32_t *v = f;
		snprintf(buf, cap, "%ux%u", v[0], v[1]);
		return;
	}
	case SETTING_ENUM: {
		uint32_t v = *(const uint32_t *)f, n = 0;
		while (s->names[n])
			n++;
		snprintf(buf, cap, "%s", v < n ? s->names[v] : "?");
		return;
	}
	case SETTING_STRING:
	case SETTING_WORD:
	case SETTING_DISPLAY_MODE:
	case SETTING_SCENE: {
		const char *v = *(const char *const *)f;
		snprintf(buf, cap, "%s", v ? v : s->none ? s->none : "");
		return;
	}
	}
}

/* >>checks between settings */

/* "--history-tap 7" for the command line, "history_tap 7" for a board */
static void
name_value(const struct cli *c, const struct setting *s, bool board, char *buf, size_t cap)
{
	char v[64];
	settings_format(s, c, v, sizeof(v));
	snprintf(buf, cap, "%s %s", board ? s->key : s->option, v);
}

int
settings_check(const struct cli *c)
{
	const struct setting *tap = settings_find_option("--history-tap", strlen("--history-tap"), CLI_CMD_RUN);
	const struct setting *it = settings_find_option("--iterations", strlen("--iterations"), CLI_CMD_RUN);
	if (!tap || !it)
		return 0; /* both are rows of the table above */
	int32_t at = c->origin[settings_index(tap)];
	/* a tap given past the last iteration is an error (under auto, past
	 * the fewest any device runs); the default follows fewer iterations
	 * down (cli_finish) */
	bool autoit = c->render.iterations == SVGF_ITERATIONS_AUTO;
	uint32_t last = autoit ? SVGF_ITERATIONS_FEWEST : c->render.iterations;
	if (at != SETTING_DEFAULT && c->render.history_tap > last) {
		char a[80], b[80];
		bool board = at > 0;
		name_value(c, tap, board, a, sizeof(a));
		name_value(c, it, board, b, sizeof(b));
		const char *why = autoit ? " (" STR(SVGF_ITERATIONS_CPU) " on CPUs, " STR(SVGF_ITERATIONS_GPU) " on GPUs)" : "";
		if (board)
			return err_input(c->board_path, at, "%s must be at most %s%s", a, b, why);
		return err_fail(FAUST_EXIT_USAGE, "%s must be at most %s%s (see faust --help)", a, b, why);
	}
	return 0;
}
