/* fuzz_scene.c: libFuzzer target for the scene parser, from memory (no files).
 * Any input must give 0 or an exit code with a message: never a crash,
 * an out-of-bounds read, a hang or exit(). */
#include "mesh_load.h"
#include "scene.h"

#include <stdint.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* small enough that huge requests (teapot 128, subdivide 6) fail the
 * up-front memory checks fast instead of timing out; libFuzzer's data is
 * its own exact-size heap block, so ASan sees any read past the end */
#define FUZZ_ARENA (2u << 20)

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static void *mem;
	static arena a;
	if (!mem)
		mem = malloc(FUZZ_ARENA);
	arena_init(&a, "fuzz", mem, FUZZ_ARENA);
	struct scene s;
	/* relative mesh paths start in tests/data (run from the repository root) */
	scene_parse(&a, "fuzz.scene", "tests/data", data, size, &s);
	return 0;
}
