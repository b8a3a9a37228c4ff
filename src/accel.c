/* accel.c: BLAS and TLAS (see accel.h). */
#include "accel.h"

#include "err.h"
#include "vkutil.h"

#include <string.h>

static VkDeviceSize
align_up(VkDeviceSize x, VkDeviceSize a)
{
	return (x + a - 1) / a * a;
}

static void
blas_geometry(const struct geom *geo, struct gpumem *m, uint32_t mesh, VkAccelerationStructureGeometryKHR *gm,
	      VkAccelerationStructureBuildRangeInfoKHR *range)
{
	const struct scene_mesh *me = &geo->scene->meshes[mesh];
	memset(gm, 0, sizeof(*gm));
	gm->sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR;
	gm->geometryType = VK_GEOMETRY_TYPE_TRIANGLES_KHR;
	gm->flags = VK_GEOMETRY_OPAQUE_BIT_KHR;
	VkAccelerationStructureGeometryTrianglesDataKHR *t = &gm->geometry.triangles;
	t->sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_TRIANGLES_DATA_KHR;
	t->vertexFormat = VK_FORMAT_R32G32B32_SFLOAT;
	t->vertexStride = 3 * sizeof(float);
	t->maxVertex = me->vertex_count ? me->vertex_count - 1 : 0;
	t->indexType = VK_INDEX_TYPE_UINT32;
	if (m) {
		t->vertexData.deviceAddress = gpumem_get(m, geo->positions)->address +
					      (VkDeviceAddress)geo->first_vertex[mesh] * 12;
		t->indexData.deviceAddress = gpumem_get(m, geo->indices)->address +
					     (VkDeviceAddress)geo->first_index[mesh] * 4;
	}
	if (range) {
		memset(range, 0, sizeof(*range));
		range->primitiveCount = me->triangle_count;
	}
}

static void
tlas_geometry(struct accel *ac, struct gpumem *m, uint32_t slot, VkAccelerationStructureGeometryKHR *gm)
{
	memset(gm, 0, sizeof(*gm));
	gm->sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR;
	gm->geometryType = VK_GEOMETRY_TYPE_INSTANCES_KHR;
	gm->flags = VK_GEOMETRY_OPAQUE_BIT_KHR;
	gm->geometry.instances.sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_INSTANCES_DATA_KHR;
	if (m)
		gm->geometry.instances.data.deviceAddress = gpumem_get(m, ac->tlas_instances[slot])->address;
}

static VkBuildAccelerationStructureFlagsKHR
tlas_flags(const struct accel *ac)
{
	VkBuildAccelerationStructureFlagsKHR f = VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_TRACE_BIT_KHR;
	if (ac->dynamic && ac->update_mode != ACCEL_TLAS_REBUILD)
		f |= VK_BUILD_ACCELERATION_STRUCTURE_ALLOW_UPDATE_BIT_KHR;
	return f;
}

int
accel_plan(struct accel *ac, struct gpu *g, struct gpumem *m, arena *a, const struct geom *geo,
	   bool dynamic, uint32_t update_mode)
{
	const struct scene *s = geo->scene;
	memset(ac, 0, sizeof(*ac));
	ac->dynamic = dynamic;
	ac->update_mode = update_mode;
	if (update_mode == ACCEL_TLAS_AUTO)
		ac->update_mode = s->instance_count <= ACCEL_REBUILD_MAX ? ACCEL_TLAS_REBUILD : ACCEL_TLAS_REFIT;
	ac->blas_count = s->mesh_count;
	ac->blas = arena_push(a, VkAccelerationStructureKHR, s->mesh_count);
	ac->blas_buf = arena_push(a, uint32_t, s->mesh_count);
	ac->blas_size = arena_push(a, VkDeviceSize, s->mesh_count);
	ac->blas_addr = arena_push(a, VkDeviceAddress, s->mesh_count);
	const VkBufferUsageFlags as_use = VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_STORAGE_BIT_KHR |
					  VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT;
	const VkDeviceSize salign = g->as_props.minAccelerationStructureScratchOffsetAlignment;
	VkDeviceSize scratch = 0;
	for (uint32_t i = 0; i < s->mesh_count; i++) {
		VkAccelerationStructureGeometryKHR gm;
		blas_geometry(geo, NULL, i, &gm, NULL);
		VkAccelerationStructureBuildGeometryInfoKHR bi = {
			VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR};
		bi.type = VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR;
		bi.flags = VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_TRACE_BIT_KHR;
		bi.mode = VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
		bi.geometryCount = 1;
		bi.pGeometries = &gm;
		VkAccelerationStructureBuildSizesInfoKHR sz = {
			VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_SIZES_INFO_KHR};
		uint32_t prims = s->meshes[i].triangle_count;
		g->vkGetAccelerationStructureBuildSizesKHR(g->device,
							   VK_ACCELERATION_STRUCTURE_BUILD_TYPE_DEVICE_KHR, &bi,
							   &prims, &sz);
		ac->blas_size[i] = sz.accelerationStructureSize;
		if (sz.buildScratchSize > scratch)
			scratch = sz.buildScratchSize;
		char name[GPUMEM_NAME_MAX];
		snprintf(name, sizeof(name), "BLAS %s", s->meshes[i].name);
		TRY(gpumem_buffer(m, name, GPUMEM_PASS_ACCEL, sz.accelerationStructureSize, as_use, 0,
				  VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, &ac->blas_buf[i]));
	}
	VkAccelerationStructureGeometryKHR gm;
	tlas_geometry(ac, NULL, 0, &gm);
	VkAccelerationStructureBuildGeometryInfoKHR bi = {
		VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR};
	bi.type = VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR;
	bi.flags = tlas_flags(ac);
	bi.mode = VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
	bi.geometryCount = 1;
	bi.pGeometries = &gm;
	VkAccelerationStructureBuildSizesInfoKHR sz = {VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_SIZES_INFO_KHR};
	uint32_t n = s->instance_count;
	g->vkGetAccelerationStructureBuildSizesKHR(g->device, VK_ACCELERATION_STRUCTURE_BUILD_TYPE_DEVICE_KHR, &bi,
						   &n, &sz);
	ac->tlas_size = sz.accelerationStructureSize;
	if (sz.buildScratchSize > scratch)
		scratch = sz.buildScratchSize;
	if (sz.updateScratchSize > scratch)
		scratch = sz.updateScratchSize;
	for (uint32_t f = 0; f < FRAME_LAG; f++) {
		char name[GPUMEM_NAME_MAX];
		snprintf(name, sizeof(name), "TLAS [%u]", f);
		TRY(gpumem_buffer(m, name, GPUMEM_PASS_ACCEL, sz.accelerationStructureSize, as_use, 0,
				  VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, &ac->tlas_buf[f]));
		snprintf(name, sizeof(name), "TLAS instances [%u]", f);
		TRY(gpumem_buffer(m, name, GPUMEM_PASS_ACCEL,
				  (VkDeviceSize)n * sizeof(VkAccelerationStructureInstanceKHR),
				  VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT |
					  VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR,
				  VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, 0,
				  &ac->tlas_instances[f]));
	}
	ac->scratch_size = align_up(scratch, salign) + salign;
	TRY(gpumem_buffer(m, "AS build scratch", GPUMEM_PASS_SCRATCH, ac->scratch_size,
			  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT, 0,
			  VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, &ac->scratch));
	/* BLAS builds at upload, TLAS builds at the start of a frame */
	gpumem_use(m, ac->scratch, GPUMEM_AT_UPLOAD | GPUMEM_AT_TLAS, GPUMEM_AT_UPLOAD | GPUMEM_AT_TLAS, false);
	return 0;
}

int
accel_create(struct accel *ac, struct gpu *g, struct gpumem *m)
{
	VkAccelerationStructureCreateInfoKHR ci = {VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_CREATE_INFO_KHR};
	for (uint32_t i = 0; i < ac->blas_count; i++) {
		ci.buffer = gpumem_get(m, ac->blas_buf[i])->buffer;
		ci.size = ac->blas_size[i];
		ci.type = VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR;
		VK_CHECK(g->vkCreateAccelerationStructureKHR(g->device, &ci, &g->alloc, &ac->blas[i]));
		VkAccelerationStructureDeviceAddressInfoKHR ai = {
			VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_DEVICE_ADDRESS_INFO_KHR};
		ai.accelerationStructure = ac->blas[i];
		ac->blas_addr[i] = g->vkGetAccelerationStructureDeviceAddressKHR(g->device, &ai);
	}
	for (uint32_t f = 0; f < FRAME_LAG; f++) {
		ci.buffer = gpumem_get(m, ac->tlas_buf[f])->buffer;
		ci.size = ac->tlas_size;
		ci.type = VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR;
		VK_CHECK(g->vkCreateAccelerationStructureKHR(g->device, &ci, &g->alloc, &ac->tlas[f]));
	}
	return 0;
}

static VkDeviceAddress
scratch_address(struct accel *ac, struct gpu *g, struct gpumem *m)
{
	VkDeviceSize a = g->as_props.minAccelerationStructureScratchOffsetAlignment;
	return align_up(gpumem_get(m, ac->scratch)->address, a);
}

/* Builds that share the scratch buffer must not overlap. */
static void
as_barrier(VkCommandBuffer cmd)
{
	const VkPipelineStageFlags stages =
		VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR | VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR;
	const VkAccessFlags access = VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR |
				     VK_ACCESS_ACCELERATION_STRUCTURE_READ_BIT_KHR | VK_ACCESS_SHADER_READ_BIT;
	vkutil_barrier(cmd, stages, access, stages, access);
}

void
accel_build_blas(struct accel *ac, struct gpu *g, struct gpumem *m, const struct geom *geo, VkCommandBuffer cmd)
{
	for (uint32_t i = 0; i < ac->blas_count; i++) {
		VkAccelerationStructureGeometryKHR gm;
		VkAccelerationStructureBuildRangeInfoKHR range;
		blas_geometry(geo, m, i, &gm, &range);
		VkAccelerationStructureBuildGeometryInfoKHR bi = {
			VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR};
		bi.type = VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR;
		bi.flags = VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_TRACE_BIT_KHR;
		bi.mode = VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
		bi.dstAccelerationStructure = ac->blas[i];
		bi.geometryCount = 1;
		bi.pGeometries = &gm;
		bi.scratchData.deviceAddress = scratch_address(ac, g, m);
		const VkAccelerationStructureBuildRangeInfoKHR *pr = &range;
		g->vkCmdBuildAccelerationStructuresKHR(cmd, 1, &bi, &pr);
		as_barrier(cmd);
	}
}

static void
write_tlas_instances(struct accel *ac, struct gpumem *m, const struct geom *geo, uint32_t slot, double t)
{
	const struct scene *s = geo->scene;
	VkAccelerationStructureInstanceKHR *inst = gpumem_get(m, ac->tlas_instances[slot])->map;
	for (uint32_t i = 0; i < s->instance_count; i++) {
		float w[16];
		scene_instance_matrix(&s->instances[i], t, w);
		VkAccelerationStructureInstanceKHR *d = &inst[i];
		memset(d, 0, sizeof(*d));
		/* VkTransformMatrixKHR is row-major 3x4; ours is column-major 4x4 */
		for (int r = 0; r < 3; r++)
			for (int c = 0; c < 4; c++)
				d->transform.matrix[r][c] = w[c * 4 + r];
		d->instanceCustomIndex = i;
		d->mask = 0xFF;
		d->instanceShaderBindingTableRecordOffset = 0;
		d->flags = VK_GEOMETRY_INSTANCE_TRIANGLE_FACING_CULL_DISABLE_BIT_KHR;
		d->accelerationStructureReference = ac->blas_addr[s->instances[i].mesh];
	}
}

void
accel_record_tlas(struct accel *ac, struct gpu *g, struct gpumem *m, const struct geom *geo, uint32_t slot,
		  double t, VkCommandBuffer cmd)
{
	if (ac->tlas_built[slot] && !ac->dynamic)
		return; /* static scene: built once */
	write_tlas_instances(ac, m, geo, slot, t);
	bool refit = ac->tlas_built[slot] && ac->update_mode != ACCEL_TLAS_REBUILD;
	VkAccelerationStructureGeometryKHR gm;
	tlas_geometry(ac, m, slot, &gm);
	VkAccelerationStructureBuildGeometryInfoKHR bi = {
		VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR};
	bi.type = VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR;
	bi.flags = tlas_flags(ac);
	bi.mode = refit ? VK_BUILD_ACCELERATION_STRUCTURE_MODE_UPDATE_KHR : VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
	bi.srcAccelerationStructure = refit ? ac->tlas[slot] : VK_NULL_HANDLE;
	bi.dstAccelerationStructure = ac->tlas[slot];
	bi.geometryCount = 1;
	bi.pGeometries = &gm;
	bi.scratchData.deviceAddress = scratch_address(ac, g, m);
	VkAccelerationStructureBuildRangeInfoKHR range = {0};
	range.primitiveCount = geo->scene->instance_count;
	const VkAccelerationStructureBuildRangeInfoKHR *pr = &range;
	as_barrier(cmd); /* the scratch buffer may still be in use by the last build */
	g->vkCmdBuildAccelerationStructuresKHR(cmd, 1, &bi, &pr);
	as_barrier(cmd);
	ac->tlas_built[slot] = true;
}

void
accel_destroy(struct accel *ac, struct gpu *g)
{
	for (uint32_t f = FRAME_LAG; f-- > 0;)
		if (ac->tlas[f])
			g->vkDestroyAccelerationStructureKHR(g->device, ac->tlas[f], &g->alloc);
	for (uint32_t i = ac->blas_count; i-- > 0;)
		if (ac->blas[i])
			g->vkDestroyAccelerationStructureKHR(g->device, ac->blas[i], &g->alloc);
}
