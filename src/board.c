/* board.c: board.conf parsing and lookup (see board.h, board/README.md). */
#include "board.h"

#include "cli.h"
#include "err.h"
#include "settings.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* A board file is a handful of lines; anything larger is not one. */
#define BOARD_FILE_MAX (64u * 1024u)
#define BOARD_PATH_MAX 4096

/* >>parse */

static int
is_blank(char c)
{
	return c == ' ' || c == '\t' || c == '\r';
}

int
board_parse(arena *a, const char *file, const char *text, size_t len, struct cli *c)
{
	int first_line[SETTINGS_MAX] = {0};
	char buf[1024];
	int line = 0;
	c->board_path = file;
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
		const struct setting *s = settings_find_key(key);
		if (s == NULL)
			return err_input(file, line, "unknown key '%s'", key);
		uint32_t k = settings_index(s);
		if (first_line[k] != 0)
			return err_input(file, line, "duplicate key '%s' (first given on line %d)", key,
					 first_line[k]);
		if (value[0] == '\0')
			return err_input(file, line, "%s: no value", key);
		first_line[k] = line;
		/* checked whatever the command line gave; taken only where it gave nothing */
		struct cli scratch = *c;
		char err[256];
		if (settings_parse(s, value, &scratch, a, err, sizeof(err)) != 0)
			return err_input(file, line, "%s: %s", key, err);
		if (c->origin[k] != SETTING_CLI) {
			settings_copy(s, c, &scratch);
			c->origin[k] = line;
		}
	}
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
load_file(arena *a, const char *path, struct cli *out)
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
	return board_parse(a, arena_strndup(a, path, strlen(path)), text, len, out);
}

int
board_installed_dir(char *buf, size_t cap)
{
	char exe[BOARD_PATH_MAX];
	ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
	if (n <= 0)
		return -1;
	exe[n] = '\0';
	char *slash = strrchr(exe, '/');
	if (slash == NULL)
		return -1;
	*slash = '\0'; /* PREFIX/bin */
	size_t len = (size_t)(slash - exe);
	int m = len >= 4 && strcmp(exe + len - 4, "/bin") == 0
			? snprintf(buf, cap, "%.*s/share/faust/board", (int)(len - 4), exe)
			: snprintf(buf, cap, "%s/../share/faust/board", exe);
	return m > 0 && (size_t)m < cap ? 0 : -1;
}

int
board_load(arena *a, const char *name_or_path, struct cli *out)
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
	char installed[BOARD_PATH_MAX];
	const char *dirs[3] = {env && env[0] ? env : NULL,
			       board_installed_dir(installed, sizeof(installed)) == 0 ? installed : NULL, "./board"};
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
