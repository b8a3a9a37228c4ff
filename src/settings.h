/* settings.h: the one table of faust's settings.
 *
 * Each row (settings.c, rows[]) is one setting: its command-line option,
 * its board.conf key, its type and range, its default, the commands it
 * applies to and its help text. The command-line parser (cli.c), the board
 * parser (board.c), --help, the man page and board/README.md's key table
 * (help.c) all read it, so they agree on defaults, limits and messages by
 * construction. A default is text parsed like input: what the docs print
 * is what the parser takes.
 *
 * A value is checked when it is read; out of range is an error, never a
 * clamp. settings_parse writes its message without a location: the command
 * line puts "--spp: " in front, a board "file:line: spp: ".
 * Does not: read files or argv (board.c, cli.c), or print help (help.c).
 * Lifetime: the table is static; parsed strings live in the arena given to
 * settings_parse (or, with none, in the text passed in: argv).
 */
#ifndef FAUST_SETTINGS_H
#define FAUST_SETTINGS_H

#include "arena.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* rows in the table; struct cli keeps an origin per row */
#define SETTINGS_MAX 128

enum setting_type {
	SETTING_FLAG,         /* bool: --x (and --no-x where it has a key); key: yes|no */
	SETTING_U32,          /* whole number in min..max; none: the word for 0 */
	SETTING_FLOAT,        /* finite number in [min, max], or (min, max] with min_open */
	SETTING_STRING,       /* any text up to max bytes (0: no limit); none: the word for NULL */
	SETTING_WORD,         /* [A-Za-z0-9._-] up to max bytes; none: the word for NULL */
	SETTING_SIZE,         /* WxH, each side in min..max: two uint32_t, width first */
	SETTING_ENUM,         /* one of names[]: uint32_t index */
	SETTING_DISPLAY_MODE, /* WxH or WxH@Hz (Hz 1..max); none ("preferred"): NULL */
	SETTING_SCENE,        /* a path, or builtin:cornell (none: NULL) */
};

/* where a setting's value came from (struct cli.origin[]); > 0: board line */
#define SETTING_DEFAULT 0
#define SETTING_CLI (-1)

struct setting {
	const char *option;  /* "--spp"; NULL: board only */
	const char *key;     /* board key "spp"; NULL: command line only */
	enum setting_type type;
	size_t offset;       /* into struct cli */
	uint32_t commands;   /* bit per enum cli_command it applies to */
	double min, max;     /* U32, FLOAT, SIZE ranges; STRING/WORD: max length; DISPLAY_MODE: max Hz */
	bool min_open;       /* FLOAT: min itself is out of range */
	const char *const *names; /* ENUM: the values, NULL-terminated */
	const char *none;    /* STRING, WORD, SCENE, DISPLAY_MODE: the word that means NULL; U32: the word for none_u32 */
	uint32_t none_u32;   /* U32 with none: the value the word stands for (0, where 0 is out of range; --iterations auto: SVGF_ITERATIONS_AUTO) */
	const char *def;     /* the default as text; NULL: zero, false, NULL */
	uint32_t alt_commands; /* these commands default to alt_def instead */
	const char *alt_def;
	/* run's default, where it is not def: run is the kiosk (faust alone
	 * too; settings shows what run would run with), and takes the point
	 * the accuracy sweep's front chose (docs/accuracy.md, Defaults), while
	 * render, bench, reference and accuracy keep the reference renderer's */
	const char *kiosk_def;
	const char *arg;     /* argument name in help ("N") */
	const char *help;    /* one line */
};

struct cli;

uint32_t settings_count(void);
const struct setting *settings_at(uint32_t i);
/* The value names of the enum options that other modules print too (JSON,
 * labels), indexed by value, NULL-terminated: PIXEL_FILTER_*, enum
 * taa_setting, enum sigma_l_variance. Here, not with their passes, so that
 * the table links without the Vulkan code (the board fuzz target). */
extern const char *const settings_pixel_filter_names[];
extern const char *const settings_taa_names[];
extern const char *const settings_sigma_l_variance_names[];
extern const char *const settings_atrous_kernel_names[];
uint32_t settings_index(const struct setting *s);
/* Does the row apply to the command? (every keyed row applies to `settings`) */
bool settings_applies(const struct setting *s, uint32_t command);
/* The row for an option name (len bytes of name, "--spp") that applies to
 * command, else any row of that name, else NULL. */
const struct setting *settings_find_option(const char *name, size_t len, uint32_t command);
const struct setting *settings_find_key(const char *key);
/* The default text of s for command (alt_def or kiosk_def where it applies); may be NULL. */
const char *settings_default(const struct setting *s, uint32_t command);
/* Does the command take the kiosk's defaults (run, and settings)? */
bool settings_is_kiosk(uint32_t command);

/* Every row's default for command into c; origins SETTING_DEFAULT. */
void settings_defaults(struct cli *c, uint32_t command);
/* Parses text into s's field of c. Strings are copied into a (NULL: c keeps
 * the pointer to text). Returns 0, or -1 with the reason in err (no location). */
int settings_parse(const struct setting *s, const char *text, struct cli *c, arena *a, char *err,
		   size_t cap);
/* Copies s's field from src to dst. */
void settings_copy(const struct setting *s, struct cli *dst, const struct cli *src);
/* s's value in c as text the parser takes back. */
void settings_format(const struct setting *s, const struct cli *c, char *buf, size_t cap);
/* The values s takes, for help and docs ("1..65536", "raw, temporal, svgf"). */
void settings_values(const struct setting *s, char *buf, size_t cap);

/* Checks between settings (history tap within the iterations), after the
 * board and the command line are both in. Prints the reason, naming where
 * the value came from; returns 0, FAUST_EXIT_USAGE (the command line's
 * value) or FAUST_EXIT_INPUT (the board's). */
int settings_check(const struct cli *c);

#endif
