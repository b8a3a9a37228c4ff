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
 * The keys, their values, ranges and defaults are the settings table's
 * (settings.h): a key takes what its command-line option takes, with the
 * same message. A profile is read over a struct cli that already holds the
 * defaults and the command line: a key the command line gave is checked
 * but does not replace the command line's value. Every key may appear at
 * most once.
 *
 * Does not: touch Vulkan or KMS, or check that a scene file or device exists
 * (the renderer does that when it opens them); check settings against each
 * other (cli_finish, after the board).
 * Lifetime: strings (scene, path) live in the arena passed to board_load or
 * board_parse.
 */
#ifndef FAUST_BOARD_H
#define FAUST_BOARD_H

#include "arena.h"

#include <stddef.h>

struct cli;

/* Finds and reads a profile into c. name_or_path: a path if it contains '/'
 * or ends in ".conf"; otherwise a NAME looked up as NAME/board.conf in, in
 * order, $FAUST_BOARD_DIR, ../share/faust/board beside the running binary
 * (where make install and the package put the profiles) and ./board (first
 * file that exists). Returns 0, FAUST_EXIT_INPUT ("file:line: what is
 * wrong", or no such board) or FAUST_EXIT_IO. */
int board_load(arena *a, const char *name_or_path, struct cli *c);

/* Parses len bytes of board.conf text into c; file names the text in
 * messages (and c->board_path). Returns 0 or FAUST_EXIT_INPUT. */
int board_parse(arena *a, const char *file, const char *text, size_t len, struct cli *c);

/* The installed profiles' directory: ../share/faust/board beside the
 * running binary, into buf. Returns 0, or -1 if the binary's path is unknown. */
int board_installed_dir(char *buf, size_t cap);

#endif
