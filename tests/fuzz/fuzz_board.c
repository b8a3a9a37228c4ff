/* fuzz_board.c: libFuzzer target for the board profile parser, from memory
 * (no files). Any input must give 0 or an exit code with a message: never a
 * crash, an out-of-bounds read, a hang or exit(). */
#include "board.h"
#include "cli.h"
#include "fuzz_arena.h"
#include "settings.h"

#include <string.h>

#define FUZZ_ARENA (1u << 20) /* a profile is a few hundred bytes */

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct cli c;
	memset(&c, 0, sizeof(c));
	settings_defaults(&c, CLI_CMD_RUN);
	board_parse(fuzz_arena(FUZZ_ARENA), "fuzz/board.conf", (const char *)data, size, &c);
	return 0;
}
