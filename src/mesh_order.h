/* mesh_order.h: spatial order of a mesh's triangles and vertices.
 *
 * lavapipe's BVH builder keeps triangles in input order, so a mesh in file
 * order (the armadillo) traced 130-150x slower than the same mesh sorted
 * along a space-filling curve. mesh_order_morton() sorts triangles by the
 * 30-bit Morton code of their centroid (LSD radix sort, 3 x 10 bits) and
 * renumbers vertices by first use (unused vertices are dropped). The scene
 * loader applies it to every mesh it loads or generates (mesh option
 * `order sah` picks mesh_order_sah() instead, `order file` neither).
 *
 * In place: the mesh's arrays keep their addresses; scratch is pushed and
 * released inside the call. Does not: change the set of triangles, their
 * winding, or positions and normals of used vertices.
 */
#ifndef FAUST_MESH_ORDER_H
#define FAUST_MESH_ORDER_H

#include "scene.h"

/* 0, or FAUST_EXIT_MEMORY after a message if scratch does not fit. */
int mesh_order_morton(arena *a, struct scene_mesh *m);
/* The leaf order of a binned SAH BVH (16 bins, leaves of at most 4
 * triangles, depth first), vertices by first use. Slower to compute than
 * Morton order (O(n log n) with larger constants); same guarantees. */
int mesh_order_sah(arena *a, struct scene_mesh *m);
/* Spreads the low 10 bits of x to every third bit (exposed for tests). */
uint32_t mesh_order_spread10(uint32_t x);

#endif
