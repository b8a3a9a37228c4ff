/* teapot.h: the Utah teapot, tessellated from Newell's Bezier patches.
 *
 * The classic 32 bicubic patches over 306 control points (rim, body, lid,
 * knob, handle, spout, bottom; public domain) are typed in as a table, so
 * there is no data file to ship and any triangle count can be had. Level N
 * evaluates an N x N grid of quads per patch, welds vertices that coincide
 * (patch seams are evaluated bit-identically, so welding is exact) and drops
 * the triangles that collapse at the lid and bottom poles:
 * 64 N^2 - 8 N triangles.
 *
 * Frame: y up (the data is z up), base at y = 0, lid at y = 3.15, spout
 * towards +x. Memory: the mesh's arrays only; scratch is released.
 */
#ifndef FAUST_TEAPOT_H
#define FAUST_TEAPOT_H

#include "scene.h"

#define TEAPOT_MAX_LEVEL 128

/* level 1..TEAPOT_MAX_LEVEL. 0, or an exit code after a message (level out
 * of range, arena too small). */
int teapot_generate(arena *a, struct scene_mesh *m, uint32_t level);
/* Bytes of arena teapot_generate needs at a level (upper bound). */
uint64_t teapot_bytes(uint32_t level);

#endif
