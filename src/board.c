/* board.c: board.conf parsing and lookup (see board.h, board/README.md). */
#include "board.h"

#include "err.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* A board file is a handful of lines; anything larger is not one. */
#define BOARD_FILE_MAX (64u * 1024u)
#define BOARD_PATH_MAX 4096

static const char *const key_names[BOARD_KEY_COUNT] = {
#define X(e, s) [BOARD_KEY_##e] = s,
	BOARD_KEY_LIST(X)
#undef X
};

static const char *const present_names[] = {
	[BOARD_PRESENT_AUTO] = "auto",
	[BOARD_PRESENT_KMS] = "kms",
	[BOARD_PRESENT_VK_DISPLAY] = "vk-display",
	[BOARD_PRESENT_HEADLESS] = "headless",
};

static const char *const gbuffer_names[] = {"raster", "trace"}; /* enum gbuffer_source's order */

static const char *const mode_names[] = {
	[BOARD_MODE_RAW] = "raw",
	[BOARD_MODE_TEMPORAL] = "temporal",
	[BOARD_MODE_SVGF] = "svgf",
};

static const char *const yes_no_names[] = {"no", "yes"}; /* index: the bool */

const char *
board_key_name(uint32_t key)
{
	return key < BOARD_KEY_COUNT ? key_names[key] : NULL;
}

const char *
board_present_name(uint32_t present)
{
	return present < ARRAY_SIZE(present_names) ? present_names[present] : "?";
}

const char *
board_mode_name(uint32_t mode)
{
	return mode < ARRAY_SIZE(mode_names) ? mode_names[mode] : "?";
}

void
board_defaults(struct board_profile *p)
{
	memset(p, 0, sizeof(*p));
	snprintf(p->name, sizeof(p->name), "default");
	p->width = 320;
	p->height = 240;
	snprintf(p->connector, sizeof(p->connector), "auto");
	p->present = BOARD_PRESENT_AUTO;
	p->spp = 1;
	p->bounces = 2;
	p->mode = BOARD_MODE_SVGF;
	/* Schied et al. 2017 (SVGF) use alpha = 0.2 for colour and moments,
	 * five a-trous iterations, and the first iteration's output as history. */
	p->color_alpha = 0.2f;
	p->moments_alpha = 0.2f;
	p->iterations = 5;
	p->history_tap = 0;
	p->split_lighting = false; /* one filter for all light, as the paper's default */
	p->scene = "builtin:cornell";
	p->arena_mib = 64;
	p->device_budget_mib = 0;
	p->fps_cap = 0;
	snprintf(p->device, sizeof(p->device), "auto");
}

/* >>values */

/* Parses all of s as a decimal integer in lo..hi. */
static int
parse_u32(const char *file, int line, const char *key, const char *s, uint32_t lo, uint32_t hi,
	  uint32_t *out)
{
	const char *c = s;
	if (*c == '\0')
		return err_input(file, line, "%s: expected an integer in %u..%u, got '%s'", key, lo,
				 hi, s);
	for (; *c; c++)
		if (*c < '0' || *c > '9')
			return err_input(file, line, "%s: expected an integer in %u..%u, got '%s'",
					 key, lo, hi, s);
	errno = 0;
	unsigned long long v = strtoull(s, NULL, 10);
	if (errno != 0 || v < lo || v > hi)
		return err_input(file, line, "%s: %s is out of range %u..%u", key, s, lo, hi);
	*out = (uint32_t)v;
	return 0;
}

/* A blend weight: a finite number in (0, 1]. */
static int
parse_alpha(const char *file, int line, const char *key, const char *s, float *out)
{
	char *end = NULL;
	errno = 0;
	double v = strtod(s, &end);
	if (*s == '\0' || end == NULL || *end != '\0' || errno == ERANGE || v != v)
		return err_input(file, line, "%s: expected a number in (0, 1], got '%s'", key, s);
	if (!(v > 0.0 && v <= 1.0))
		return err_input(file, line, "%s: %s is out of range (0, 1]", key, s);
	*out = (float)v;
	return 0;
}

/* "WxH" with both in 1..BOARD_SIZE_MAX; rest receives what follows H. */
static int
parse_wxh(const char *s, uint32_t *w, uint32_t *h, const char **rest)
{
	const char *c = s;
	unsigned long long v[2] = {0, 0};
	for (int i = 0; i < 2; i++) {
		if (*c < '0' || *c > '9')
			return -1;
		while (*c >= '0' && *c <= '9') {
			v[i] = v[i] * 10 + (unsigned long long)(*c - '0');
			if (v[i] > 0xffffffffull)
				return -1;
			c++;
		}
		if (i == 0) {
			if (*c != 'x')
				return -1;
			c++;
		}
	}
	*w = (uint32_t)v[0];
	*h = (uint32_t)v[1];
	*rest = c;
	return 0;
}

static int
parse_enum(const char *file, int line, const char *key, const char *s, const char *const *names,
	   uint32_t count, uint32_t *out)
{
	char list[128];
	size_t used = 0;
	for (uint32_t i = 0; i < count; i++) {
		if (strcmp(s, names[i]) == 0) {
			*out = i;
			return 0;
		}
		int n = snprintf(list + used, sizeof(list) - used, "%s%s", i ? ", " : "", names[i]);
		if (n > 0 && (size_t)n < sizeof(list) - used)
			used += (size_t)n;
	}
	return err_input(file, line, "%s: '%s' is not one of %s", key, s, list);
}

/* A name made of [A-Za-z0-9._-], at most cap-1 bytes. */
static int
parse_word(const char *file, int line, const char *key, const char *s, char *out, size_t cap)
{
	size_t n = strlen(s);
	if (n >= cap)
		return err_input(file, line, "%s: '%s' is too long (at most %zu characters)", key, s,
				 cap - 1);
	for (const char *c = s; *c; c++) {
		int ok = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
			 (*c >= '0' && *c <= '9') || *c == '.' || *c == '_' || *c == '-';
		if (!ok)
			return err_input(file, line,
					 "%s: '%s' may only hold letters, digits, '.', '_' and '-'",
					 key, s);
	}
	memcpy(out, s, n + 1);
	return 0;
}

int
board_set(arena *a, struct board_profile *p, const char *key, const char *value,
	  const char *file, int line)
{
	uint32_t k = 0;
	while (k < BOARD_KEY_COUNT && strcmp(key, key_names[k]) != 0)
		k++;
	if (k == BOARD_KEY_COUNT)
		return err_input(file, line, "unknown key '%s'", key);
	if (value[0] == '\0')
		return err_input(file, line, "%s: no value", key);

	switch ((enum board_key)k) {
	case BOARD_KEY_NAME:
		TRY(parse_word(file, line, key, value, p->name, sizeof(p->name)));
		break;
	case BOARD_KEY_SIZE: {
		uint32_t w, h;
		const char *rest;
		if (parse_wxh(value, &w, &h, &rest) != 0 || *rest != '\0')
			return err_input(file, line, "size: expected WxH, got '%s'", value);
		if (w < 1 || h < 1 || w > BOARD_SIZE_MAX || h > BOARD_SIZE_MAX)
			return err_input(file, line, "size: %s is out of range 1x1..%ux%u", value,
					 BOARD_SIZE_MAX, BOARD_SIZE_MAX);
		p->width = w;
		p->height = h;
		break;
	}
	case BOARD_KEY_CONNECTOR:
		TRY(parse_word(file, line, key, value, p->connector, sizeof(p->connector)));
		break;
	case BOARD_KEY_DISPLAY_MODE: {
		if (strcmp(value, "preferred") == 0) {
			p->display_width = p->display_height = p->display_refresh = 0;
			break;
		}
		uint32_t w, h, hz = 0;
		const char *rest;
		if (parse_wxh(value, &w, &h, &rest) != 0 || (*rest != '\0' && *rest != '@'))
			return err_input(file, line,
					 "display_mode: expected WxH[@Hz] or 'preferred', got '%s'",
					 value);
		if (w < 1 || h < 1 || w > BOARD_SIZE_MAX || h > BOARD_SIZE_MAX)
			return err_input(file, line, "display_mode: %s is out of range 1x1..%ux%u",
					 value, BOARD_SIZE_MAX, BOARD_SIZE_MAX);
		if (*rest == '@')
			TRY(parse_u32(file, line, "display_mode refresh", rest + 1, 1,
				      BOARD_REFRESH_MAX, &hz));
		p->display_width = w;
		p->display_height = h;
		p->display_refresh = hz;
		break;
	}
	case BOARD_KEY_PRESENT:
		TRY(parse_enum(file, line, key, value, present_names, ARRAY_SIZE(present_names),
			       &p->present));
		break;
	case BOARD_KEY_SPP:
		TRY(parse_u32(file, line, key, value, 1, BOARD_SPP_MAX, &p->spp));
		break;
	case BOARD_KEY_BOUNCES:
		TRY(parse_u32(file, line, key, value, 0, BOARD_BOUNCES_MAX, &p->bounces));
		break;
	case BOARD_KEY_MODE:
		TRY(parse_enum(file, line, key, value, mode_names, ARRAY_SIZE(mode_names),
			       &p->mode));
		break;
	case BOARD_KEY_GBUFFER:
		TRY(parse_enum(file, line, key, value, gbuffer_names, ARRAY_SIZE(gbuffer_names), &p->gbuffer));
		break;
	case BOARD_KEY_COLOR_ALPHA:
		TRY(parse_alpha(file, line, key, value, &p->color_alpha));
		break;
	case BOARD_KEY_MOMENTS_ALPHA:
		TRY(parse_alpha(file, line, key, value, &p->moments_alpha));
		break;
	case BOARD_KEY_ITERATIONS:
		TRY(parse_u32(file, line, key, value, 0, BOARD_ITERATIONS_MAX, &p->iterations));
		break;
	case BOARD_KEY_HISTORY_TAP:
		TRY(parse_u32(file, line, key, value, 0, BOARD_ITERATIONS_MAX - 1,
			      &p->history_tap));
		break;
	case BOARD_KEY_SPLIT_LIGHTING: {
		uint32_t yes = 0;
		TRY(parse_enum(file, line, key, value, yes_no_names, ARRAY_SIZE(yes_no_names), &yes));
		p->split_lighting = yes != 0;
		break;
	}
	case BOARD_KEY_SCENE:
		if (strncmp(value, "builtin:", 8) == 0 && strcmp(value, "builtin:cornell") != 0)
			return err_input(file, line,
					 "scene: unknown built-in '%s' (there is builtin:cornell)",
					 value);
		p->scene = arena_strndup(a, value, strlen(value));
		break;
	case BOARD_KEY_ARENA_MIB:
		TRY(parse_u32(file, line, key, value, 1, BOARD_ARENA_MIB_MAX, &p->arena_mib));
		break;
	case BOARD_KEY_DEVICE_BUDGET_MIB:
		TRY(parse_u32(file, line, key, value, 0, BOARD_BUDGET_MIB_MAX,
			      &p->device_budget_mib));
		break;
	case BOARD_KEY_FPS_CAP:
		TRY(parse_u32(file, line, key, value, 0, BOARD_FPS_CAP_MAX, &p->fps_cap));
		break;
	case BOARD_KEY_DEVICE:
		if (strlen(value) >= sizeof(p->device))
			return err_input(file, line, "device: '%s' is too long (at most %zu characters)",
					 value, sizeof(p->device) - 1);
		memcpy(p->device, value, strlen(value) + 1);
		break;
	case BOARD_KEY_COUNT:
		break;
	}
	p->set |= 1u << k;
	return 0;
}

void
board_merge(struct board_profile *dst, const struct board_profile *src)
{
	for (uint32_t k = 0; k < BOARD_KEY_COUNT; k++) {
		if (!(src->set & (1u << k)))
			continue;
		switch ((enum board_key)k) {
		case BOARD_KEY_NAME: memcpy(dst->name, src->name, sizeof(dst->name)); break;
		case BOARD_KEY_SIZE:
			dst->width = src->width;
			dst->height = src->height;
			break;
		case BOARD_KEY_CONNECTOR:
			memcpy(dst->connector, src->connector, sizeof(dst->connector));
			break;
		case BOARD_KEY_DISPLAY_MODE:
			dst->display_width = src->display_width;
			dst->display_height = src->display_height;
			dst->display_refresh = src->display_refresh;
			break;
		case BOARD_KEY_PRESENT: dst->present = src->present; break;
		case BOARD_KEY_SPP: dst->spp = src->spp; break;
		case BOARD_KEY_BOUNCES: dst->bounces = src->bounces; break;
		case BOARD_KEY_MODE: dst->mode = src->mode; break;
		case BOARD_KEY_GBUFFER: dst->gbuffer = src->gbuffer; break;
		case BOARD_KEY_COLOR_ALPHA: dst->color_alpha = src->color_alpha; break;
		case BOARD_KEY_MOMENTS_ALPHA: dst->moments_alpha = src->moments_alpha; break;
		case BOARD_KEY_ITERATIONS: dst->iterations = src->iterations; break;
		case BOARD_KEY_HISTORY_TAP: dst->history_tap = src->history_tap; break;
		case BOARD_KEY_SPLIT_LIGHTING: dst->split_lighting = src->split_lighting; break;
		case BOARD_KEY_SCENE: dst->scene = src->scene; break;
		case BOARD_KEY_ARENA_MIB: dst->arena_mib = src->arena_mib; break;
		case BOARD_KEY_DEVICE_BUDGET_MIB: dst->device_budget_mib = src->device_budget_mib; break;
		case BOARD_KEY_FPS_CAP: dst->fps_cap = src->fps_cap; break;
		case BOARD_KEY_DEVICE: memcpy(dst->device, src->device, sizeof(dst->device)); break;
		case BOARD_KEY_COUNT: break;
		}
		dst->set |= 1u << k;
	}
}

/* >>parse */

static int
is_blank(char c)
{
	return c == ' ' || c == '\t' || c == '\r';
}

int
board_parse(arena *a, const char *file, const char *text, size_t len, struct board_profile *out)
{
	int first_line[BOARD_KEY_COUNT] = {0};
	char buf[1024];
	int line = 0;
	board_defaults(out);
	for (size_t at = 0; at < len;) {
		size_t end = at;
		while (end < len && text[end] != '\n')
			end++;
		line++;
		size_t n = end - at;
		const char *src = text + at;
		at = end + 1;
		if (n >= sizeof(buf))
			return err_input(file, line, "line too long (at most %zu characters)",
					 sizeof(buf) - 1);
		if (memchr(src, '\0', n) != NULL)
			return err_input(file, line, "NUL byte in the line");
		memcpy(buf, src, n);
		buf[n] = '\0';
		/* a comment: '#' at the start or after a blank, so a value may hold '#' */
		for (size_t i = 0; i < n; i++) {
			if (buf[i] == '#' && (i == 0 || is_blank(buf[i - 1]))) {
				buf[i] = '\0';
				n = i;
				break;
			}
		}
		while (n > 0 && is_blank(buf[n - 1]))
			buf[--n] = '\0';
		char *key = buf;
		while (is_blank(*key))
			key++;
		if (*key == '\0')
			continue;
		char *eq = strchr(key, '=');
		if (eq == NULL)
			return err_input(file, line, "expected 'key = value', got '%s'", key);
		char *value = eq + 1;
		char *kend = eq;
		while (kend > key && is_blank(kend[-1]))
			kend--;
		*kend = '\0';
		while (is_blank(*value))
			value++;
		if (*key == '\0')
			return err_input(file, line, "expected 'key = value': no key before '='");
		uint32_t k = 0;
		while (k < BOARD_KEY_COUNT && strcmp(key, key_names[k]) != 0)
			k++;
		if (k < BOARD_KEY_COUNT && first_line[k] != 0)
			return err_input(file, line, "duplicate key '%s' (first given on line %d)", key,
					 first_line[k]);
		TRY(board_set(a, out, key, value, file, line));
		first_line[k] = line;
	}
	/* checked after all lines, as either key may come first */
	if (out->history_tap >= out->iterations && out->iterations > 0 &&
	    (out->set & (BOARD_BIT(HISTORY_TAP) | BOARD_BIT(ITERATIONS))))
		return err_input(file,
				 first_line[BOARD_KEY_HISTORY_TAP] ? first_line[BOARD_KEY_HISTORY_TAP]
								   : first_line[BOARD_KEY_ITERATIONS],
				 "history_tap %u must be less than iterations %u", out->history_tap,
				 out->iterations);
	return 0;
}

/* >>lookup */

static int
is_path(const char *s)
{
	size_t n = strlen(s);
	return strchr(s, '/') != NULL || (n >= 5 && strcmp(s + n - 5, ".conf") == 0);
}

static int
load_file(arena *a, const char *path, struct board_profile *out)
{
	FILE *f = fopen(path, "rb");
	/* an input file: exit 3 whatever is wrong with it (README, exit codes) */
	if (f == NULL)
		return err_input(path, 0, "cannot open board file: %s", strerror(errno));
	struct stat st;
	if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
		fclose(f);
		return err_input(path, 0, "board file is not a regular file");
	}
	if (st.st_size > (off_t)BOARD_FILE_MAX) {
		fclose(f);
		return err_input(path, 0, "larger than %u bytes; not a board file", BOARD_FILE_MAX);
	}
	/* the text stays in the arena (a few hundred bytes): the profile's
	 * strings are pushed after it, so it can not be popped */
	size_t cap = (size_t)st.st_size;
	char *text = arena_push(a, char, cap + 1);
	size_t len = fread(text, 1, cap, f);
	int bad = ferror(f);
	fclose(f);
	if (bad)
		return err_input(path, 0, "cannot read board file: %s", strerror(errno));
	TRY(board_parse(a, path, text, len, out));
	out->path = arena_strndup(a, path, strlen(path));
	return 0;
}

int
board_load(arena *a, const char *name_or_path, struct board_profile *out)
{
	if (is_path(name_or_path))
		return load_file(a, name_or_path, out);

	for (const char *c = name_or_path; *c; c++) {
		int ok = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
			 (*c >= '0' && *c <= '9') || *c == '_' || *c == '-' || *c == '.';
		if (!ok || name_or_path[0] == '.')
			return err_fail(FAUST_EXIT_INPUT,
					"bad board name '%s' (letters, digits, '_', '-', '.')",
					name_or_path);
	}
	if (name_or_path[0] == '\0')
		return err_fail(FAUST_EXIT_INPUT, "empty board name");

	const char *env = getenv("FAUST_BOARD_DIR");
	const char *dirs[3] = {env && env[0] ? env : NULL, FAUST_BOARD_DIR_DEFAULT, "./board"};
	char tried[3 * 256] = "";
	size_t used = 0;
	for (size_t i = 0; i < ARRAY_SIZE(dirs); i++) {
		if (dirs[i] == NULL)
			continue;
		char path[BOARD_PATH_MAX];
		int n = snprintf(path, sizeof(path), "%s/%s/board.conf", dirs[i], name_or_path);
		if (n < 0 || (size_t)n >= sizeof(path))
			continue;
		FILE *f = fopen(path, "rb");
		if (f != NULL) {
			fclose(f);
			return load_file(a, path, out);
		}
		int m = snprintf(tried + used, sizeof(tried) - used, "%s%s", used ? ", " : "", path);
		if (m > 0 && (size_t)m < sizeof(tried) - used)
			used += (size_t)m;
	}
	return err_fail(FAUST_EXIT_INPUT, "no board '%s' (tried %s)", name_or_path, tried);
}
