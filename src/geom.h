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
 * Keyframed emission (scene_features.emission_keyed): materials and the
 * light list are host-visible, one copy per frame slot, rewritten each
 * frame from the emission at its time (geom_write_emission); otherwise
 * both slots name one buffer, written once.
 * Lifetime: geom_plan (before gpumem_allocate), geom_upload, geom_write_instances
 * and geom_write_emission per frame.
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
	uint32_t positions, normals, indices, staging; /* gpumem ids */
	uint32_t materials[FRAME_LAG];  /* MaterialData[]; one id twice unless emission is keyed */
	bool emission_keyed;            /* materials and lights are rewritten per frame */
	uint32_t instances[FRAME_LAG]; /* InstanceData[], host-visible */
	/* >>NEE: emissive triangles (LightHeader + LightTri[]), host-visible,
	 * written once at upload; a one-entry placeholder unless nee and the
	 * scene emits. light_count 0: NEE cannot run. */
	uint32_t lights[FRAME_LAG];     /* one id twice unless emission is keyed */
	uint32_t light_count;
	float *light_area;           /* light_count world areas (t = 0: motion is rigid) */
	struct LightTri *light_tris; /* light_count, in the permanent arena */
};

/* nee: build the emissive-triangle CDF for light sampling. */
int geom_plan(struct geom *g, struct gpumem *m, arena *a, const struct scene *s, bool nee);
/* Records the staging copies into cmd (staging filled on the host first). */
void geom_upload(struct geom *g, struct gpumem *m, VkCommandBuffer cmd);
/* Instance data for time t (and prev_t for the move since: to_prev);
 * whether any instance moved. */
bool geom_write_instances(struct geom *g, struct gpumem *m, uint32_t slot, double t, double prev_t);
/* Keyframed emission: slot's materials and light CDF at time t (no-op otherwise). */
void geom_write_emission(struct geom *g, struct gpumem *m, uint32_t slot, double t);

#endif
