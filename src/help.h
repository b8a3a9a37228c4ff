/* help.h: faust's help, version, manual page and board key table, all
 * printed from the settings table (settings.h) and the command and exit
 * code lists (cli.h, err.h), so none of them can drift from the parser.
 * Does not: parse anything.
 */
#ifndef FAUST_HELP_H
#define FAUST_HELP_H

#include <stdint.h>
#include <stdio.h>

struct cli;

/* The commands and exit codes (command >= CLI_CMD_COUNT or CLI_CMD_HELP),
 * or one command's options with their ranges and defaults. */
void help_usage(FILE *out, uint32_t command);
/* "faust 0.1.0 (git abc1234)" */
void help_version(FILE *out);
/* faust(1) as roff (make man). */
void help_man(FILE *out);
/* board/README.md's key table as Markdown (make docs, tests/cli/settings.sh). */
void help_board_keys(FILE *out);
/* `faust settings`: every board key's value in c as a board.conf line,
 * with where it came from. */
void help_settings(FILE *out, const struct cli *c);

#endif
