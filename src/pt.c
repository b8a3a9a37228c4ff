/* pt.c: the ray tracing pipeline and its shader binding table (see pt.h). */
#include "pt.h"

#include "err.h"
#include "shared.h"
#include "vkutil.h"

#include <string.h>

enum { STAGE_RGEN, STAGE_MISS, STAGE_CHIT, STAGE_COUNT };
enum { GROUP_RGEN, GROUP_MISS, GROUP_HIT, GROUP_COUNT };

static VkDeviceSize
align_up(VkDeviceSize x, VkDeviceSize a)
{
	return (x + a - 1) / a * a;
}

int
pt_plan(struct pt *p, struct gpu *g, struct gpumem *m)
{
	memset(p, 0, sizeof(*p));
	const VkPhysicalDeviceRayTracingPipelinePropertiesKHR *rp = &g->rt_props;
	p->handle_stride = align_up(rp->shaderGroupHandleSize, rp->shaderGroupHandleAlignment);
	/* one group per region, each region at shaderGroupBaseAlignment */
	VkDeviceSize region = align_up(p->handle_stride, rp->shaderGroupBaseAlignment);
	return gpumem_buffer(m, "shader binding table", GPUMEM_PASS_PT, region * GROUP_COUNT + rp->shaderGroupBaseAlignment,
			     VK_BUFFER_USAGE_SHADER_BINDING_TABLE_BIT_KHR | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
			     VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, 0, &p->sbt);
}

int
pt_create(struct pt *p, struct gpu *g, struct gpumem *m, VkPipelineLayout layout, const struct pt_variant *v)
{
	p->variant = *v;
	static const char *const names[STAGE_COUNT] = {"pt_rgen", "pt_rmiss", "pt_rchit"};
	static const VkShaderStageFlagBits stages[STAGE_COUNT] = {
		VK_SHADER_STAGE_RAYGEN_BIT_KHR, VK_SHADER_STAGE_MISS_BIT_KHR, VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR};
	VkShaderModule mods[STAGE_COUNT] = {0};
	VkPipelineShaderStageCreateInfo st[STAGE_COUNT];
	VkBool32 spec_data[6] = {v->mirrors, v->emissive, v->russian_roulette, v->count_rays, v->nee, v->gbuffer};
	VkSpecializationMapEntry entries[] = {
		{SC_MIRRORS, 0, sizeof(VkBool32)},
		{SC_EMISSIVE, sizeof(VkBool32), sizeof(VkBool32)},
		{SC_RUSSIAN_ROULETTE, 2 * sizeof(VkBool32), sizeof(VkBool32)},
		{SC_COUNT_RAYS, 3 * sizeof(VkBool32), sizeof(VkBool32)},
		{SC_NEE, 4 * sizeof(VkBool32), sizeof(VkBool32)}, /* >>NEE */
		{SC_GBUFFER, 5 * sizeof(VkBool32), sizeof(VkBool32)}, /* >>SVGF */
	};
	VkSpecializationInfo spec = {ARRAY_SIZE(entries), entries, sizeof(spec_data), spec_data};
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

void
pt_record(struct pt *p, struct gpu *g, VkCommandBuffer cmd, VkPipelineLayout layout, VkDescriptorSet set,
	  uint32_t x, uint32_t y, uint32_t w, uint32_t h)
{
	vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, p->pipeline);
	vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, layout, 0, 1, &set, 0, NULL);
	const struct TracePush push = {{x, y, w, h}};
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
