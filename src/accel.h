/* accel.h: acceleration structures: one BLAS per mesh, a TLAS per frame slot.
 *
 * accel_plan() asks the driver for build sizes (vkGetAccelerationStructure-
 * BuildSizesKHR needs counts, not data) and declares the storage and one
 * scratch buffer (the largest build's; builds are serialised by barriers) in
 * the memory plan. After allocation, accel_create() makes the objects and
 * accel_build_blas() records the BLAS builds. accel_record_tlas() rebuilds
 * or refits a slot's TLAS when something moved (never for static scenes).
 */
#ifndef FAUST_ACCEL_H
#define FAUST_ACCEL_H

#include "geom.h"

enum accel_tlas_update {
	ACCEL_TLAS_AUTO = 0, /* rebuild up to ACCEL_REBUILD_MAX instances, refit above (measured: README) */
	ACCEL_TLAS_REFIT,
	ACCEL_TLAS_REBUILD,
};

/* On lavapipe a rebuild of the showcase's 9-instance TLAS costs 0.038 ms
 * against 0.032 ms for a refit, and keeps the tree as good as new while the
 * armadillo orbits; a refit only pays off for thousands of instances. */
#define ACCEL_REBUILD_MAX 1024

struct accel {
	uint32_t blas_count;
	VkAccelerationStructureKHR *blas;
	uint32_t *blas_buf;        /* gpumem ids */
	VkDeviceSize *blas_size;
	VkDeviceAddress *blas_addr;
	VkAccelerationStructureKHR tlas[FRAME_LAG];
	uint32_t tlas_buf[FRAME_LAG];
	uint32_t tlas_instances[FRAME_LAG]; /* VkAccelerationStructureInstanceKHR[], host-visible */
	VkDeviceSize tlas_size;
	uint32_t scratch;
	VkDeviceSize scratch_size;
	bool dynamic;              /* some instance moves: TLAS updated per frame */
	uint32_t update_mode;      /* enum accel_tlas_update */
	bool tlas_built[FRAME_LAG];
};

int accel_plan(struct accel *ac, struct gpu *g, struct gpumem *m, arena *a, const struct geom *geo,
	       bool dynamic, uint32_t update_mode);
int accel_create(struct accel *ac, struct gpu *g, struct gpumem *m);
/* Records every BLAS build (and the static TLASes), with barriers. */
void accel_build_blas(struct accel *ac, struct gpu *g, struct gpumem *m, const struct geom *geo,
		      VkCommandBuffer cmd);
/* Writes slot's TLAS instances for time t and records its build or refit. */
void accel_record_tlas(struct accel *ac, struct gpu *g, struct gpumem *m, const struct geom *geo,
		       uint32_t slot, double t, VkCommandBuffer cmd);
void accel_destroy(struct accel *ac, struct gpu *g);

#endif
