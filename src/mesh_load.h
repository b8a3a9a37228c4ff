/* mesh_load.h: triangle meshes from OFF, OBJ and PLY files, and the steps
 * every mesh goes through before the renderer sees it.
 *
 * The parsers read a memory buffer (mesh_parse_*), so the fuzzers need no
 * files; mesh_load_file() reads a file into arena scratch and picks the
 * parser by extension. All of them finish with mesh_finish(): degenerate
 * triangles dropped (counted in one warning line), positions checked finite,
 * area-weighted vertex normals where the file has none, unit normals that are
 * never NaN, and bounds.
 *
 * Bad input: one line "file:line: what" (text) or "file: byte offset N: what"
 * (binary PLY) and FAUST_EXIT_INPUT; a mesh too big for the arena gives
 * FAUST_EXIT_MEMORY with the sizes. Counts read from headers are checked
 * against the bytes left before anything is pushed.
 *
 * Memory: the result's three arrays are the only thing left in the arena;
 * scratch (the file bytes, tables) is released by mesh_keep(), which slides
 * the arrays down over it. Pointers into the arena taken during a call are
 * therefore stale afterwards. Does not: reorder triangles (mesh_order.h),
 * subdivide (subdivide.h).
 *
 * Where each function is: mesh_parse_off, mesh_parse_obj and mesh_parse_ply
 * in mesh_off.c, mesh_obj.c and mesh_ply.c, the rest in mesh_load.c. The
 * text formats read through text.h, the tokenizer the scene parser uses too.
 */
#ifndef FAUST_MESH_LOAD_H
#define FAUST_MESH_LOAD_H

#include "scene.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* Largest vertex or triangle count we accept: indices are uint32 and
 * 3*count must fit too. */
#define MESH_MAX_COUNT (UINT32_MAX / 4u)

int mesh_parse_off(arena *a, const char *name, const uint8_t *data, size_t size,
		   struct scene_mesh *out);
int mesh_parse_obj(arena *a, const char *name, const uint8_t *data, size_t size,
		   struct scene_mesh *out);
int mesh_parse_ply(arena *a, const char *name, const uint8_t *data, size_t size,
		   struct scene_mesh *out);
/* By extension (.off, .obj, .ply, any case). */
int mesh_load_file(arena *a, const char *path, struct scene_mesh *out);
/* Reads a whole file into the arena (NUL appended, not counted in *size).
 * A file larger than what the arena has left is refused with a message. */
int mesh_read_file(arena *a, const char *path, uint8_t **data, size_t *size);

/* m->positions/indices set (normals may be NULL: computed). Drops
 * degenerate triangles (a warning line names the file and the count unless
 * quiet), fixes normals, computes bounds. Returns 0 or an exit code (a mesh
 * left with no triangles is an input error). */
int mesh_finish(arena *a, const char *name, struct scene_mesh *m, bool quiet);
/* Moves m's arrays down to where t began and releases everything else
 * pushed since then. */
void mesh_keep(arena_temp t, struct scene_mesh *m);
/* A parser's last step: with r == 0, mesh_finish (not quiet) then mesh_keep
 * from tmp; with r != 0, or when finishing fails, everything pushed since tmp
 * is released and m zeroed. Returns 0 or the exit code. */
int mesh_parsed(arena *a, arena_temp tmp, const char *name, struct scene_mesh *m, int r);
/* Growing triangle list for parsers that learn the count as they go: each
 * add pushes 3 indices right after the previous ones (nothing else may be
 * pushed in between). Returns 0 or FAUST_EXIT_MEMORY after a message. */
struct mesh_tris {
	arena *a;
	uint32_t *base;
	uint32_t count;
};
int mesh_tris_add(struct mesh_tris *tl, const char *name, uint32_t i0, uint32_t i1, uint32_t i2);
/* Copies the basename of path (without directories) into m->name. */
void mesh_set_name(struct scene_mesh *m, const char *path);

#endif
