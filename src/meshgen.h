/* meshgen.h: built-in meshes, generated into the arena.
 *
 * All are centred on the origin: the unit quad lies in the XZ plane facing +Y
 * with side 1, the box is the unit cube [-0.5, 0.5]^3 with flat normals, the
 * sphere has radius 1 (an icosphere: level L has 20*4^L triangles).
 * Does not: load files (mesh_*.c) or reorder triangles (mesh_order.c).
 */
#ifndef FAUST_MESHGEN_H
#define FAUST_MESHGEN_H

#include "scene.h"

void meshgen_quad(arena *a, struct scene_mesh *m);
void meshgen_box(arena *a, struct scene_mesh *m);
/* level 0..7 */
void meshgen_sphere(arena *a, struct scene_mesh *m, uint32_t level);
/* Recomputes bounds from positions. */
void mesh_compute_bounds(struct scene_mesh *m);

#endif
