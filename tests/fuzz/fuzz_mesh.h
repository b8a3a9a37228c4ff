/* fuzz_mesh.h: the body every mesh-parser fuzz target shares, from memory
 * (no files). Any input must give 0 or an exit code with a message: never
 * a crash, an out-of-bounds read, a hang or exit().
 *   FUZZ_MESH_TARGET(mesh_parse_off, "fuzz.off")
 */
#ifndef FAUST_FUZZ_MESH_H
#define FAUST_FUZZ_MESH_H

#include "fuzz_arena.h"
#include "mesh_load.h"
#include "scene.h"

#define FUZZ_ARENA (32u << 20)

#define FUZZ_MESH_TARGET(parse, name)                                        \
	int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)         \
	{                                                                    \
		struct scene_mesh m;                                         \
		parse(fuzz_arena(FUZZ_ARENA), name, data, size, &m);         \
		return 0;                                                    \
	}

#endif
