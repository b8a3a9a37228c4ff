/* board.h: board profiles, board/<name>/board.conf.
 *
 * A board profile holds the settings that suit one machine (internal size,
 * display, presentation backend, sample counts, denoiser, memory budgets).
 * The file format is `key = value`, one per line; see board/README.md:
 *
 *   # comment (a '#' that starts a line, or follows a blank, to the line's end)
 *   name = qemu-x86_64
 *   size = 64x48
 *
 * Every key may appear at most once. Each field has a bit in `set`, so a
 * command line parsed into a second profile (board_set) can be laid over a
 * file's profile with board_merge, replacing only what the user gave.
 * Values that a key does not give keep board_defaults' value.
 *
 * Does not: touch Vulkan or KMS, or check that a scene file or device exists
 * (the renderer does that when it opens them).
 * Lifetime: strings (scene, path) live in the arena passed to board_load or
 * board_set; the profile itself is a plain value the caller owns.
 */
#ifndef FAUST_BOARD_H
#define FAUST_BOARD_H

#include "arena.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifndef FAUST_BOARD_DIR_DEFAULT
#define FAUST_BOARD_DIR_DEFAULT "/usr/local/share/faust/board"
#endif

/* X(enum suffix, key text) in file order; the enum gives each its set bit. */
#define BOARD_KEY_LIST(X)                                                    \
	X(NAME, "name")                                                      \
	X(SIZE, "size")                                                      \
	X(CONNECTOR, "connector")                                            \
	X(DISPLAY_MODE, "display_mode")                                      \
	X(PRESENT, "present")                                                \
	X(SPP, "spp")                                                        \
	X(BOUNCES, "bounces")                                                \
	X(MODE, "mode")                                                      \
	X(GBUFFER, "gbuffer")                                                \
	X(COLOR_ALPHA, "color_alpha")                                        \
	X(MOMENTS_ALPHA, "moments_alpha")                                    \
	X(ITERATIONS, "iterations")                                          \
	X(HISTORY_TAP, "history_tap")                                        \
	X(SPLIT_LIGHTING, "split_lighting")                                  \
	X(SCENE, "scene")                                                    \
	X(ARENA_MIB, "arena_mib")                                            \
	X(DEVICE_BUDGET_MIB, "device_budget_mib")                            \
	X(FPS_CAP, "fps_cap")                                                \
	X(DEVICE, "device")

enum board_key {
#define X(e, s) BOARD_KEY_##e,
	BOARD_KEY_LIST(X)
#undef X
	BOARD_KEY_COUNT
};

#define BOARD_BIT(e) (1u << BOARD_KEY_##e)

enum board_present {
	BOARD_PRESENT_AUTO = 0,   /* vk-display if the device has it, else kms (never headless: no display is exit 7) */
	BOARD_PRESENT_KMS,        /* libdrm page flips (kms.h) */
	BOARD_PRESENT_VK_DISPLAY, /* VK_KHR_display */
	BOARD_PRESENT_HEADLESS,   /* no display */
};

enum board_mode {
	BOARD_MODE_RAW = 0,  /* path tracer output as is */
	BOARD_MODE_TEMPORAL, /* temporal accumulation only */
	BOARD_MODE_SVGF,     /* temporal + variance-guided a-trous filter */
};

#define BOARD_NAME_MAX 64
#define BOARD_CONNECTOR_MAX 32
#define BOARD_DEVICE_MAX 64
/* Limits a value must lie within; the reasons are in board.c's key table. */
#define BOARD_SIZE_MAX 16384u
#define BOARD_SPP_MAX 1024u
#define BOARD_BOUNCES_MAX 64u
#define BOARD_ITERATIONS_MAX 10u
#define BOARD_REFRESH_MAX 1000u
#define BOARD_ARENA_MIB_MAX 65536u
#define BOARD_BUDGET_MIB_MAX 1048576u
#define BOARD_FPS_CAP_MAX 1000u

struct board_profile {
	uint32_t set;                    /* BOARD_BIT(key): the key was given */
	char name[BOARD_NAME_MAX];
	uint32_t width, height;          /* internal (render) resolution */
	char connector[BOARD_CONNECTOR_MAX]; /* "auto" or a kernel name: "HDMI-A-1" */
	uint32_t display_width;          /* 0: the connector's preferred mode */
	uint32_t display_height;
	uint32_t display_refresh;        /* Hz; 0: any (the highest offered) */
	uint32_t present;                /* enum board_present */
	uint32_t spp;                    /* samples per pixel per frame, >= 1 */
	uint32_t bounces;                /* path length after the camera ray */
	uint32_t mode;                   /* enum board_mode */
	uint32_t gbuffer;                /* 0 raster, 1 trace (enum gbuffer_source) */
	float color_alpha;               /* temporal blend weight of the new frame, (0, 1] */
	float moments_alpha;             /* same, for the luminance moments */
	uint32_t iterations;             /* a-trous iterations */
	uint32_t history_tap;            /* iteration whose output feeds the history, < iterations */
	bool split_lighting;             /* filter direct and indirect light apart (temporal, svgf) */
	const char *scene;               /* a file path or "builtin:cornell" */
	uint32_t arena_mib;              /* permanent arena */
	uint32_t device_budget_mib;      /* 0: no budget */
	uint32_t fps_cap;                /* 0: uncapped (display-paced) */
	char device[BOARD_DEVICE_MAX];   /* "auto", an index "0", or a name substring */
	const char *path;                /* the file it came from; NULL if none */
};

/* Fills p with the built-in defaults and clears every set bit. */
void board_defaults(struct board_profile *p);

/* Finds and parses a profile. name_or_path: a path if it contains '/' or
 * ends in ".conf"; otherwise a NAME looked up as NAME/board.conf in, in
 * order, $FAUST_BOARD_DIR, FAUST_BOARD_DIR_DEFAULT and ./board (first file
 * that exists). out starts from board_defaults. Returns 0, FAUST_EXIT_INPUT
 * ("file:line: what is wrong", or no such board) or FAUST_EXIT_IO. */
int board_load(arena *a, const char *name_or_path, struct board_profile *out);

/* Parses len bytes of board.conf text; file names the text in messages.
 * out starts from board_defaults. Returns 0 or FAUST_EXIT_INPUT. */
int board_parse(arena *a, const char *file, const char *text, size_t len,
		struct board_profile *out);

/* Sets one key from its text, as a file line would (without the duplicate
 * check): the command line's way in. Errors print "file:line: ..." (line 0:
 * "file: ...") and return FAUST_EXIT_INPUT. */
int board_set(arena *a, struct board_profile *p, const char *key, const char *value,
	      const char *file, int line);

/* Copies into dst every field whose bit is set in src, and sets those bits. */
void board_merge(struct board_profile *dst, const struct board_profile *src);

/* The key's text ("spp"), or NULL for an unknown key. */
const char *board_key_name(uint32_t key);
const char *board_present_name(uint32_t present);
const char *board_mode_name(uint32_t mode);

#endif
