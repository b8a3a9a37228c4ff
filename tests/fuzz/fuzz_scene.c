/* fuzz_scene.c: libFuzzer target for the scene parser, from memory (no files).
 * Any input must give 0 or an exit code with a message: never a crash,
 * an out-of-bounds read, a hang or exit(). */
#include "fuzz_arena.h"
#include "scene.h"

/* 2 MiB: with 32 MiB a level-6 sphere's SAH order took 12 s under ASan */
#define FUZZ_ARENA (2u << 20)

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct scene s;
	/* relative mesh paths start in tests/data (run from the repository root) */
	scene_parse(fuzz_arena(FUZZ_ARENA), "fuzz.scene", "tests/data", data, size, &s);
	return 0;
}
