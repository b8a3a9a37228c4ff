/* cli.c: the command line over the settings table (see cli.h). */
#include "cli.h"

#include "err.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
_Static_assert(CLI_CMD_COUNT <= 32, "a row's commands are a 32-bit mask");

const char *
cli_command_name(uint32_t command)
{
	return command < CLI_CMD_COUNT ? command_names[command] : "?";
}

const char *
cli_command_text(uint32_t command)
{
	return command < CLI_CMD_COUNT ? command_texts[command] : "?";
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

static uint32_t
find_command(const char *name)
{
	uint32_t k = 0;
	while (k < CLI_CMD_COUNT && strcmp(name, command_names[k]) != 0)
		k++;
	return k;
}

bool
cli_given(const struct cli *c, const char *name)
{
	/* a name can have one row per command family (accuracy's lists) */
	for (uint32_t i = 0; i < settings_count(); i++) {
		const struct setting *s = settings_at(i);
		if (s->option && strcmp(s->option, name) == 0 && c->origin[i] == SETTING_CLI)
			return true;
	}
	return false;
}

/* "--no-nee": a flag with a board key turned off (a board may have turned it on) */
static const struct setting *
negated_flag(const char *arg, size_t len, uint32_t command)
{
	char name[64];
	if (len < 6 || len >= sizeof(name) || strncmp(arg, "--no-", 5) != 0)
		return NULL;
	snprintf(name, sizeof(name), "--%.*s", (int)(len - 5), arg + 5);
	const struct setting *s = settings_find_option(name, len - 3, command);
	return s && s->type == SETTING_FLAG && s->key ? s : NULL;
}

int
cli_parse(struct cli *c, int argc, char **argv)
{
	memset(c, 0, sizeof(*c));
	int i = 1;
	/* faust with no command, or only options, is the kiosk; but
	 * `faust --help` and `faust --version` are about faust itself */
	c->command = CLI_CMD_RUN;
	if (argc > 1 && argv[1][0] != '-') {
		c->command = find_command(argv[1]);
		if (c->command == CLI_CMD_COUNT)
			return usage_error("unknown command '%s'", argv[1]);
		i = 2;
	} else if (argc == 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
		c->command = CLI_CMD_HELP;
	}
	settings_defaults(c, c->command);
	c->help_command = CLI_CMD_COUNT;
	const char *v = getenv("FAUST_VALIDATE");
	c->validate = v && strcmp(v, "1") == 0;

	for (; i < argc; i++) {
		const char *arg = argv[i];
		if (c->command == CLI_CMD_HELP && arg[0] != '-' && c->help_command == CLI_CMD_COUNT) {
			c->help_command = find_command(arg); /* faust help COMMAND */
			if (c->help_command == CLI_CMD_COUNT)
				return usage_error("unknown command '%s'", arg);
			continue;
		}
		if (strcmp(arg, "-h") == 0)
			arg = "--help";
		const char *eq = strchr(arg, '=');
		size_t len = eq ? (size_t)(eq - arg) : strlen(arg);
		const struct setting *s = settings_find_option(arg, len, c->command);
		const struct setting *neg = s ? NULL : negated_flag(arg, len, c->command);
		if (neg)
			s = neg;
		if (!s)
			return usage_error("unknown option '%s'", arg);
		if (!settings_applies(s, c->command))
			return usage_error("%s does not apply to '%s'", s->option, command_names[c->command]);
		const char *val;
		if (s->type == SETTING_FLAG) {
			if (eq)
				return usage_error("%.*s takes no argument", (int)len, arg);
			val = neg ? "no" : "yes";
		} else if (eq) {
			val = eq + 1;
		} else if (i + 1 < argc) {
			val = argv[++i];
		} else {
			return usage_error("%s needs an argument (%s)", s->option, s->arg);
		}
		char err[256];
		if (settings_parse(s, val, c, NULL, err, sizeof(err)) != 0)
			return usage_error("%s: %s", s->option, err);
		c->origin[settings_index(s)] = SETTING_CLI;
	}
	if (c->help && c->command == CLI_CMD_HELP)
		c->help = false; /* faust help --help: the help itself */
	return 0;
}

int
cli_finish(struct cli *c)
{
	TRY(settings_check(c));
	/* an unset history tap follows fewer iterations (it names one of them) */
	if (c->render.history_tap > c->render.iterations)
		c->render.history_tap = c->render.iterations;
	c->render.device_budget = (VkDeviceSize)c->budget_mib << 20;
	if (c->command == CLI_CMD_RENDER && c->frames == 0)
		c->frames = c->compare ? 16 : 1; /* the temporal modes want a history to show */
	if (c->command == CLI_CMD_BENCH) {
		c->render.count_rays = true;
		if (c->frames == 0)
			c->frames = 30; /* a median wants more than one sample */
	}
	return 0;
}
