/* geom.h: the scene's geometry and materials on the GPU.
 *
 * All meshes share one positions, one normals and one index buffer (mesh i
 * starts at first_vertex[i] / first_index[i]); materials sit in one buffer;
 * per-instance data (current and previous model matrices) is rewritten every
 * frame into the frame slot's host-visible buffer. Uploaded once through a
 * staging buffer that is part of the plan.
 * Lifetime: geom_plan (before gpumem_allocate), geom_upload, geom_write_instances per frame.
 */
#ifndef FAUST_GEOM_H
#define FAUST_GEOM_H

#include "gpumem.h"
#include "scene.h"
#include "shared.h"

#define FRAME_LAG 2 /* frames in flight: the CPU records one while the GPU runs the other */

struct geom {
	const struct scene *scene;
	uint32_t *first_vertex; /* per mesh */
	uint32_t *first_index;  /* per mesh */
	uint64_t vertex_count, index_count;
	uint32_t positions, normals, indices, materials, staging; /* gpumem ids */
	uint32_t instances[FRAME_LAG]; /* InstanceData[], host-visible */
};

int geom_plan(struct geom *g, struct gpumem *m, arena *a, const struct scene *s);
/* Records the staging copies into cmd (staging filled on the host first). */
void geom_upload(struct geom *g, struct gpumem *m, VkCommandBuffer cmd);
/* Instance data for time t (and t - dt for previous matrices). */
void geom_write_instances(struct geom *g, struct gpumem *m, uint32_t slot, double t, double prev_t);

#endif
