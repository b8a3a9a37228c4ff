/* fuzz_obj.c: libFuzzer target for the obj parser (fuzz_mesh.h). */
#include "fuzz_mesh.h"

FUZZ_MESH_TARGET(mesh_parse_obj, "fuzz.obj")
