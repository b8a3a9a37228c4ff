/* subdivide.h: Loop subdivision of triangle meshes.
 *
 * Standard Loop rules (Loop 1987): an interior edge point is
 * 3/8 (a + b) + 1/8 (c + d), a vertex of valence n moves to
 * (1 - n beta) v + beta sum(neighbours) with
 * beta = (5/8 - (3/8 + 1/4 cos(2 pi / n))^2) / n. Boundary edges (one
 * face) and non-manifold edges (three or more) are creases: their point is
 * the midpoint, and a vertex on exactly two of them moves to
 * 3/4 v + 1/8 (b0 + b1) along the crease; on more than two it stays.
 * Each level gives V' = V + E vertices and F' = 4F triangles; normals are
 * recomputed (area-weighted), bounds updated.
 *
 * Memory: out's arrays are pushed into a; scratch and intermediate levels
 * are released. in is not modified (nor freed). Does not: reorder.
 */
#ifndef FAUST_SUBDIVIDE_H
#define FAUST_SUBDIVIDE_H

#include "scene.h"

/* Levels applied one after another; levels 0 copies. 0, or
 * FAUST_EXIT_INPUT/MEMORY after a message when the result would not fit
 * (name is used in it). */
int subdivide_loop(arena *a, const char *name, const struct scene_mesh *in, uint32_t levels,
		   struct scene_mesh *out);
/* Bytes of arena one level needs for a mesh of v vertices and t
 * triangles, scratch included (an upper bound, for checks up front). */
uint64_t subdivide_bytes(uint64_t v, uint64_t t);

#endif
