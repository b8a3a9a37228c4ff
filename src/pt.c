/* pt.c: the path tracing pass: the ray tracing pipeline and its shader
 * binding table, or the compute tracer (see pt.h). */
#include "pt.h"

#include "err.h"
#include "shared.h"
#include "vkutil.h"

#include <string.h>

#define SPEC_COUNT 9 /* shared.h's SC_*: every one the compute tracer takes */

enum { STAGE_RGEN, STAGE_MISS, STAGE_CHIT, STAGE_COUNT };
enum { GROUP_RGEN, GROUP_MISS, GROUP_HIT, GROUP_COUNT };

static VkDeviceSize
align_up(VkDeviceSize x, VkDeviceSize a)
{
	return (x + a - 1) / a * a;
}

int
pt_plan(struct pt *p, struct gpu *g, struct gpumem *m, uint32_t tracer)
{
	memset(p, 0, sizeof(*p));
	p->sbt = UINT32_MAX;
	if (tracer == GPU_TRACER_COMPUTE)
		return 0; /* no shader binding table */
	const VkPhysicalDeviceRayTracingPipelinePropertiesKHR *rp = &g->rt_props;
	p->handle_stride = align_up(rp->shaderGroupHandleSize, rp->shaderGroupHandleAlignment);
	/* one group per region, each region at shaderGroupBaseAlignment */
	VkDeviceSize region = align_up(p->handle_stride, rp->shaderGroupBaseAlignment);
	return gpumem_buffer(m, "shader binding table", GPUMEM_PASS_PT, region * GROUP_COUNT + rp->shaderGroupBaseAlignment,
			     VK_BUFFER_USAGE_SHADER_BINDING_TABLE_BIT_KHR | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
			     VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, 0, &p->sbt);
}

/* The variant's specialization constants (shared.h's SC_*): data holds them. */
static VkSpecializationInfo
variant_spec(const struct pt_variant *v, uint32_t data[SPEC_COUNT], VkSpecializationMapEntry entries[SPEC_COUNT])
{
	const uint32_t values[SPEC_COUNT] = {v->mirrors, v->emissive, v->russian_roulette, v->count_rays, v->nee,
					     v->gbuffer, v->gradients, v->stack,            v->world_root};
	static const uint32_t ids[SPEC_COUNT] = {SC_MIRRORS, SC_EMISSIVE, SC_RUSSIAN_ROULETTE, SC_COUNT_RAYS, SC_NEE,
						 SC_GBUFFER, SC_GRADIENTS, SC_STACK,            SC_WORLD_ROOT};
	for (uint32_t i = 0; i < SPEC_COUNT; i++) {
		data[i] = values[i]; /* VkBool32 and uint32_t alike */
		entries[i] = (VkSpecializationMapEntry){ids[i], i * 4u, 4};
	}
	/* the pipeline's raygen has no traversal: the last two are the compute tracer's */
	uint32_t n = v->tracer == GPU_TRACER_COMPUTE ? SPEC_COUNT : SPEC_COUNT - 2;
	return (VkSpecializationInfo){n, entries, n * 4u, data};
}

static int
rt_pipeline_create(struct pt *p, struct gpu *g, struct gpumem *m, VkPipelineLayout layout, const struct pt_variant *v)
{
	static const char *const names[STAGE_COUNT] = {"pt_rgen", "pt_rmiss", "pt_rchit"};
	static const VkShaderStageFlagBits stages[STAGE_COUNT] = {
		VK_SHADER_STAGE_RAYGEN_BIT_KHR, VK_SHADER_STAGE_MISS_BIT_KHR, VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR};
	VkShaderModule mods[STAGE_COUNT] = {0};
	VkPipelineShaderStageCreateInfo st[STAGE_COUNT];
	uint32_t spec_data[SPEC_COUNT];
	VkSpecializationMapEntry entries[SPEC_COUNT];
	VkSpecializationInfo spec = variant_spec(v, spec_data, entries);
	int status = 0;
	for (uint32_t i = 0; i < STAGE_COUNT && status == 0; i++) {
		status = vkutil_shader_module(g, names[i], &mods[i]);
		st[i] = (VkPipelineShaderStageCreateInfo){VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
		st[i].stage = stages[i];
		st[i].module = mods[i];
		st[i].pName = "main";
		st[i].pSpecializationInfo = i == STAGE_RGEN ? &spec : NULL;
	}
	VkRayTracingShaderGroupCreateInfoKHR groups[GROUP_COUNT];
	for (uint32_t i = 0; i < GROUP_COUNT; i++) {
		groups[i] = (VkRayTracingShaderGroupCreateInfoKHR){
			VK_STRUCTURE_TYPE_RAY_TRACING_SHADER_GROUP_CREATE_INFO_KHR};
		groups[i].generalShader = VK_SHADER_UNUSED_KHR;
		groups[i].closestHitShader = VK_SHADER_UNUSED_KHR;
		groups[i].anyHitShader = VK_SHADER_UNUSED_KHR;
		groups[i].intersectionShader = VK_SHADER_UNUSED_KHR;
	}
	groups[GROUP_RGEN].type = VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR;
	groups[GROUP_RGEN].generalShader = STAGE_RGEN;
	groups[GROUP_MISS].type = VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR;
	groups[GROUP_MISS].generalShader = STAGE_MISS;
	groups[GROUP_HIT].type = VK_RAY_TRACING_SHADER_GROUP_TYPE_TRIANGLES_HIT_GROUP_KHR;
	groups[GROUP_HIT].closestHitShader = STAGE_CHIT;

	if (status == 0) {
		VkRayTracingPipelineCreateInfoKHR ci = {VK_STRUCTURE_TYPE_RAY_TRACING_PIPELINE_CREATE_INFO_KHR};
		ci.stageCount = STAGE_COUNT;
		ci.pStages = st;
		ci.groupCount = GROUP_COUNT;
		ci.pGroups = groups;
		ci.maxPipelineRayRecursionDepth = 1; /* raygen loops; hit shaders trace nothing */
		ci.layout = layout;
		VkResult r = g->vkCreateRayTracingPipelinesKHR(g->device, VK_NULL_HANDLE, VK_NULL_HANDLE, 1, &ci,
								&g->alloc, &p->pipeline);
		if (r != VK_SUCCESS)
			status = gpu_fail(r, "vkCreateRayTracingPipelinesKHR", __FILE__, __LINE__);
	}
	for (uint32_t i = 0; i < STAGE_COUNT; i++)
		if (mods[i])
			vkDestroyShaderModule(g->device, mods[i], &g->alloc);
	TRY(status);

	const VkPhysicalDeviceRayTracingPipelinePropertiesKHR *rp = &g->rt_props;
	uint8_t handles[GROUP_COUNT * 64];
	if (rp->shaderGroupHandleSize > 64)
		return err_fail(FAUST_EXIT_VULKAN, "shaderGroupHandleSize %u > 64", rp->shaderGroupHandleSize);
	VK_CHECK(g->vkGetRayTracingShaderGroupHandlesKHR(g->device, p->pipeline, 0, GROUP_COUNT,
							 GROUP_COUNT * rp->shaderGroupHandleSize, handles));
	struct gpumem_res *sbt = gpumem_get(m, p->sbt);
	VkDeviceSize base_align = rp->shaderGroupBaseAlignment;
	VkDeviceAddress base = align_up(sbt->address, base_align);
	uint8_t *map = (uint8_t *)sbt->map + (base - sbt->address);
	VkDeviceSize region = align_up(p->handle_stride, base_align);
	for (uint32_t i = 0; i < GROUP_COUNT; i++)
		memcpy(map + region * i, handles + i * rp->shaderGroupHandleSize, rp->shaderGroupHandleSize);
	p->rgen = (VkStridedDeviceAddressRegionKHR){base, region, region};
	p->miss = (VkStridedDeviceAddressRegionKHR){base + region, p->handle_stride, p->handle_stride};
	p->hit = (VkStridedDeviceAddressRegionKHR){base + 2 * region, p->handle_stride, p->handle_stride};
	memset(&p->call, 0, sizeof(p->call));
	return 0;
}

int
pt_create(struct pt *p, struct gpu *g, struct gpumem *m, VkPipelineLayout layout, const struct pt_variant *v)
{
	p->variant = *v;
	if (v->tracer == GPU_TRACER_PIPELINE)
		return rt_pipeline_create(p, g, m, layout, v);
	uint32_t spec_data[SPEC_COUNT];
	VkSpecializationMapEntry entries[SPEC_COUNT];
	VkSpecializationInfo spec = variant_spec(v, spec_data, entries);
	return vkutil_compute_pipeline(g, v->texels ? "pt_compute_comp" : "pt_compute_storage_comp", layout, &spec,
				       &p->pipeline);
}

void
pt_record(struct pt *p, struct gpu *g, VkCommandBuffer cmd, VkPipelineLayout layout, VkDescriptorSet set,
	  uint32_t x, uint32_t y, uint32_t w, uint32_t h, uint32_t top_root)
{
	const struct TracePush push = {{x, y, w, h}, {top_root, 0, 0, 0}};
	if (p->variant.tracer == GPU_TRACER_COMPUTE) {
		vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p->pipeline);
		vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 1, &set, 0, NULL);
		vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_COMPUTE_BIT, SHARED_RESOLVE_PUSH_SIZE, sizeof(push), &push);
		vkCmdDispatch(cmd, (w + PT_WORKGROUP_X - 1) / PT_WORKGROUP_X, (h + PT_WORKGROUP_Y - 1) / PT_WORKGROUP_Y, 1);
		return;
	}
	vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, p->pipeline);
	vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, layout, 0, 1, &set, 0, NULL);
	vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_RAYGEN_BIT_KHR, SHARED_RESOLVE_PUSH_SIZE, sizeof(push), &push);
	g->vkCmdTraceRaysKHR(cmd, &p->rgen, &p->miss, &p->hit, &p->call, w, h, 1);
}

void
pt_destroy(struct pt *p, struct gpu *g)
{
	if (p->pipeline)
		vkDestroyPipeline(g->device, p->pipeline, &g->alloc);
	p->pipeline = VK_NULL_HANDLE;
}
