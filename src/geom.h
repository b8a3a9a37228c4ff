/* geom.h: the scene's geometry and materials on the GPU.
 *
 * All meshes share one positions, one normals and one index buffer (mesh i
 * starts at first_vertex[i] / first_index[i]); materials sit in one buffer;
 * per-instance data (current and previous model matrices) is rewritten every
 * frame into the frame slot's host-visible buffer. Uploaded once through a
 * staging buffer that is part of the plan.
 * With nee, also the emissive triangles with a CDF over area x luminance
 * (built on the host; positions stay object-space, the shader applies the
 * instance matrix each frame so moving lights work).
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
	/* >>NEE: emissive triangles (LightHeader + LightTri[]), host-visible,
	 * written once at upload; a one-entry placeholder unless nee and the
	 * scene emits. light_count 0: NEE cannot run. */
	uint32_t lights;
	uint32_t light_count;
	double light_total;
	struct LightTri *light_tris; /* light_count, in the permanent arena */
};

/* nee: build the emissive-triangle CDF for light sampling. */
int geom_plan(struct geom *g, struct gpumem *m, arena *a, const struct scene *s, bool nee);
/* Records the staging copies into cmd (staging filled on the host first). */
void geom_upload(struct geom *g, struct gpumem *m, VkCommandBuffer cmd);
/* Instance data for time t (and t - dt for previous matrices). */
void geom_write_instances(struct geom *g, struct gpumem *m, uint32_t slot, double t, double prev_t);

#endif
