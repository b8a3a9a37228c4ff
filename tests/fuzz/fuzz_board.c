/* fuzz_board.c: libFuzzer target for the board profile parser, from memory
 * (no files). Any input must give 0 or an exit code with a message: never a
 * crash, an out-of-bounds read, a hang or exit(). */
#include "board.h"
#include "cli.h"
#include "fuzz_arena.h"
#include "renderer.h"
#include "settings.h"

#include <string.h>

/* The settings table names these; renderer.c, which defines them, brings
 * the Vulkan code this target does not link. Same enums, same names. */
const char *const renderer_pixel_filter_names[] = {
	[PIXEL_FILTER_BOX] = "box", [PIXEL_FILTER_GAUSSIAN] = "gaussian", [PIXEL_FILTER_NONE] = "none", NULL};
const char *const renderer_taa_names[] = {[TAA_AUTO] = "auto", [TAA_ON] = "on", [TAA_OFF] = "off", NULL};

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
