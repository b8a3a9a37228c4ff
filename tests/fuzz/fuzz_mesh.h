/* fuzz_mesh.h: the body every mesh-parser fuzz target shares, from memory
 * (no files). Any input must give 0 or an exit code with a message: never
 * a crash, an out-of-bounds read, a hang or exit().
 *   FUZZ_MESH_TARGET(mesh_parse_off, "fuzz.off")
 */
#ifndef FAUST_FUZZ_MESH_H
#define FAUST_FUZZ_MESH_H

#include "mesh_load.h"
#include "scene.h"

#include <stdint.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* small enough that huge requests (teapot 128, subdivide 6) fail the
 * up-front memory checks fast instead of timing out; libFuzzer's data is
 * its own exact-size heap block, so ASan sees any read past the end */
#define FUZZ_ARENA (32u << 20)

#define FUZZ_MESH_TARGET(parse, name)                                        \
	int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)         \
	{                                                                    \
		static void *mem;                                            \
		static arena a;                                              \
		if (!mem)                                                    \
			mem = malloc(FUZZ_ARENA);                            \
		arena_init(&a, "fuzz", mem, FUZZ_ARENA);                     \
		struct scene_mesh m;                                         \
		parse(&a, name, data, size, &m);                             \
		return 0;                                                    \
	}

#endif
