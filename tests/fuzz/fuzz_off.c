/* fuzz_off.c: libFuzzer target for the off parser (fuzz_mesh.h). */
#include "fuzz_mesh.h"

FUZZ_MESH_TARGET(mesh_parse_off, "fuzz.off")
