/* fuzz_ply.c: libFuzzer target for the ply parser (fuzz_mesh.h). */
#include "fuzz_mesh.h"

FUZZ_MESH_TARGET(mesh_parse_ply, "fuzz.ply")
