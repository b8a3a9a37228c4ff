/* renderer.c: the frame's passes and their shared resources (see renderer.h). */
#include "renderer.h"

#include "clock.h"
#include "err.h"
#include "shared.h"
#include "sig.h"
#include "vkutil.h"

#include <cglm/cglm.h>
#include <cglm/clipspace/persp_rh_zo.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define TIMESTAMPS_PER_SLOT (RENDER_TIMER_COUNT + 1)

const char *
renderer_timer_name(uint32_t i)
{
	static const char *const names[] = {RENDER_TIMER_LIST(X_NAME)};
	return NAME_AT(names, i);
}

/* >>split lighting: only where there is a filter to split (raw ignores it) */
static bool
split_lighting(const struct renderer *r)
{
	return r->o.split_lighting && r->o.mode != SVGF_MODE_RAW;
}

/* >>antialiasing: TAA where frames are filtered; auto: where they are jittered too */
bool
renderer_taa_enabled(const struct render_options *o)
{
	if (o->mode == SVGF_MODE_RAW)
		return false;
	return o->taa == TAA_ON || (o->taa == TAA_AUTO && o->pixel_filter != PIXEL_FILTER_NONE);
}

static bool
taa_enabled(const struct renderer *r)
{
	return renderer_taa_enabled(&r->o);
}

/* the pixel filter's frame flags: per sample in raw mode, per frame (the
 * G-buffer's jitter) in the filtered modes */
static uint32_t
filter_flags(const struct renderer *r)
{
	if (r->o.pixel_filter == PIXEL_FILTER_NONE)
		return 0;
	return (r->o.pixel_filter == PIXEL_FILTER_GAUSSIAN ? FRAME_FLAG_GAUSSIAN : 0) |
	       (r->o.mode == SVGF_MODE_RAW ? FRAME_FLAG_JITTER_SAMPLE : FRAME_FLAG_JITTER_FRAME);
}

/* >>plan: every buffer and image, before any memory exists */
static int
plan_create(struct renderer *r)
{
	struct gpu *g = r->g;
	r->tracer = r->o.tracer == GPU_TRACER_PIPELINE || r->o.tracer == GPU_TRACER_COMPUTE ? r->o.tracer : g->tracer;
	if (r->tracer == GPU_TRACER_PIPELINE && !g->has_rt)
		return err_fail(FAUST_EXIT_USAGE, "--tracer pipeline: the device was created without ray tracing");
	arena *a = &r->mem->permanent;
	gpumem_init(&r->gm, g, a, 256);
	r->gm.budget = r->o.device_budget;
	r->gm.drop_optional = r->o.drop_optional;
	/* the test hook and --view/--dump read the filter's images after the frame */
	r->gm.no_sharing = r->o.svgf_test_input || r->o.svgf_readback;
	TRY(geom_plan(&r->geo, &r->gm, a, r->scene, r->o.nee && r->features.emissive));
	/* >>tracer: the driver's acceleration structures, or faust's own BVH */
	bool compute = r->tracer == GPU_TRACER_COMPUTE;
	if (!compute)
		TRY(accel_plan(&r->ac, g, &r->gm, a, &r->geo, r->features.anything_moving, r->o.tlas_update));
	TRY(bvhaccel_plan(&r->bv, &r->gm, a, r->scene, &r->geo, compute, r->features.anything_moving,
			  r->o.tlas_update));
	TRY(pt_plan(&r->pt, g, &r->gm, r->tracer));
	/* >>SVGF: nothing but two 1x1 images in raw mode */
	struct svgf_options so = {r->o.mode,          r->o.iterations,       r->o.history_tap,
				  r->o.color_alpha,   r->o.moments_alpha,    r->o.sigma_z,
				  r->o.sigma_n,       r->o.sigma_l,          r->o.svgf_test_input,
				  r->o.svgf_readback, r->o.svgf_snap_iteration, split_lighting(r),
				  taa_enabled(r),     r->o.firefly_k,        r->o.sigma_l_variance == SIGMA_L_CENTRE,
				  false,              r->o.atrous_kernel};
	if (so.kernel == SVGF_KERNEL_AUTO)
		so.kernel = svgf_kernel_auto(g->props.deviceType);
	if (so.iterations == SVGF_ITERATIONS_AUTO)
		so.iterations = svgf_iterations_auto(g->props.deviceType);
	so.geo_copy = svgf_geo_copy(r->o.svgf_geo, g->props.deviceType);
	so.geo_optional = r->o.svgf_geo == SVGF_GEO_AUTO; /* a speed trade the budget may refuse */
	/* the test hook uploads radiance instead of tracing: its G-buffer is the raster's */
	bool traced = r->o.gbuffer == GBUFFER_TRACE && !r->o.svgf_test_input;
	/* >>temporal gradients: where frames are filtered and traced (not the test hook's uploads) */
	so.gradients = r->o.temporal_gradients && r->o.mode != SVGF_MODE_RAW && !r->o.svgf_test_input;
	TRY(gbuffer_plan(&r->gb, &r->gm, r->o.mode != SVGF_MODE_RAW, traced, so.gradients, r->o.width, r->o.height,
			 r->scene->instance_count));
	TRY(grad_plan(&r->ag, &r->gm, so.gradients, r->o.width, r->o.height));
	TRY(svgf_plan(&r->sv, &r->gm, &so, r->o.width, r->o.height));
	TRY(taa_plan(&r->taa, &r->gm, taa_enabled(r), !r->o.no_readback, r->o.width, r->o.height));
	r->taa.gamma = r->o.taa_gamma;
	uint32_t w = r->o.width, h = r->o.height;
	const VkImageUsageFlags st = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
	TRY(gpumem_image(&r->gm, "radiance", GPUMEM_PASS_PT, VK_FORMAT_R32G32B32A32_SFLOAT, w, h,
			 st | (r->o.svgf_test_input ? VK_IMAGE_USAGE_TRANSFER_DST_BIT : 0), &r->radiance));
	gpumem_why(&r->gm, r->radiance, "path tracer output: 1e5 and 1e6 fireflies (the hard cases) exceed half");
	bool filtered = r->o.mode != SVGF_MODE_RAW;
	r->resolve_in = filtered ? r->sv.remodulated : r->radiance;
	if (taa_enabled(r) && r->o.no_readback) {
		r->resolve_in = r->taa.hist_new; /* resolve tonemaps this frame's history (taa.h) */
	} else if (taa_enabled(r)) {
		/* TAA reads the remodulated image's 3x3 neighbourhood: its own output */
		TRY(gpumem_image(&r->gm, "antialiased", GPUMEM_PASS_OUTPUT, VK_FORMAT_R32G32B32A32_SFLOAT, w, h, st,
				 &r->resolve_in));
		gpumem_why(&r->gm, r->resolve_in, "radiance for resolve and readback, a: TAA's clip distance: fp32");
		gpumem_use(&r->gm, r->resolve_in, GPUMEM_AT_TAA, GPUMEM_AT_RESOLVE | GPUMEM_AT_OUTPUT, false);
	}
	gpumem_use(&r->gm, r->radiance, GPUMEM_AT_TRACE,
		   filtered ? GPUMEM_AT_TEMPORAL : GPUMEM_AT_RESOLVE | GPUMEM_AT_OUTPUT, false);
	r->radiance_ind = r->radiance;
	if (split_lighting(r)) {
		TRY(gpumem_image(&r->gm, "radiance indirect", GPUMEM_PASS_PT, VK_FORMAT_R32G32B32A32_SFLOAT, w, h, st,
				 &r->radiance_ind));
		gpumem_use(&r->gm, r->radiance_ind, GPUMEM_AT_TRACE, GPUMEM_AT_TEMPORAL, false);
	}
	/* the linear result is for readback alone; the kiosk presents the rgba8 output */
	uint32_t lw = r->o.no_readback ? 1 : w, lh = r->o.no_readback ? 1 : h;
	TRY(gpumem_image(&r->gm, "resolved", GPUMEM_PASS_OUTPUT, VK_FORMAT_R32G32B32A32_SFLOAT, lw, lh, st,
			 &r->resolved));
	TRY(gpumem_image(&r->gm, "output", GPUMEM_PASS_OUTPUT, VK_FORMAT_R8G8B8A8_UNORM, w, h, st, &r->output));
	gpumem_why(&r->gm, r->resolved, "linear radiance for .pfm and references: fp32");
	gpumem_why(&r->gm, r->output, "tonemapped sRGB, 8 bits a channel: what PNG and the display take");
	gpumem_use(&r->gm, r->resolved, GPUMEM_AT_RESOLVE, GPUMEM_AT_OUTPUT, false);
	gpumem_use(&r->gm, r->output, GPUMEM_AT_RESOLVE, GPUMEM_AT_OUTPUT, false);
	/* accumulation only when asked: no resources for disabled passes */
	uint32_t aw = r->o.accumulate ? w : 1, ah = r->o.accumulate ? h : 1;
	TRY(gpumem_image(&r->gm, "accumulation sum", GPUMEM_PASS_OUTPUT, VK_FORMAT_R32G32B32A32_SFLOAT, aw, ah, st,
			 &r->accum));
	gpumem_why(&r->gm, r->accum, "sums of up to 2^20 frames (Kahan): fp32 with its compensation");
	TRY(gpumem_image(&r->gm, "accumulation compensation", GPUMEM_PASS_OUTPUT, VK_FORMAT_R32G32B32A32_SFLOAT, aw,
			 ah, st, &r->accum_c));
	const VkMemoryPropertyFlags hv = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
	r->readback_ldr = r->readback_hdr = UINT32_MAX;
	if (!r->o.no_readback) {
		TRY(gpumem_buffer(&r->gm, "readback rgba8", GPUMEM_PASS_OUTPUT, (VkDeviceSize)w * h * 4,
				  VK_BUFFER_USAGE_TRANSFER_DST_BIT, hv, VK_MEMORY_PROPERTY_HOST_CACHED_BIT,
				  &r->readback_ldr));
		TRY(gpumem_buffer(&r->gm, "readback rgba32f", GPUMEM_PASS_OUTPUT, (VkDeviceSize)w * h * 16,
				  VK_BUFFER_USAGE_TRANSFER_DST_BIT, hv, VK_MEMORY_PROPERTY_HOST_CACHED_BIT,
				  &r->readback_hdr));
	}
	r->present_copy = UINT32_MAX;
	/* kms copy route: the CPU copies it into the scanout buffer; vk-display:
	 * the GPU copies it into the swapchain image, so device-local */
	if (r->o.display_width && r->o.display_height && r->o.display_device_copy)
		TRY(gpumem_buffer(&r->gm, "present copy (vk-display)", GPUMEM_PASS_PRESENT,
				  (VkDeviceSize)r->o.display_width * r->o.display_height * 4,
				  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT, 0,
				  VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, &r->present_copy));
	else if (r->o.display_width && r->o.display_height)
		TRY(gpumem_buffer(&r->gm, "present copy", GPUMEM_PASS_PRESENT,
				  (VkDeviceSize)r->o.display_width * r->o.display_height * 4,
				  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, hv, VK_MEMORY_PROPERTY_HOST_CACHED_BIT,
				  &r->present_copy));
	for (uint32_t f = 0; f < FRAME_LAG; f++) {
		char name[GPUMEM_NAME_MAX];
		snprintf(name, sizeof(name), "frame uniforms [%u]", f);
		TRY(gpumem_buffer(&r->gm, name, GPUMEM_PASS_UNIFORM, sizeof(struct FrameUniforms),
				  VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, hv, 0, &r->uniforms[f]));
		snprintf(name, sizeof(name), "frame statistics [%u]", f);
		TRY(gpumem_buffer(&r->gm, name, GPUMEM_PASS_UNIFORM, 4 * sizeof(uint32_t),
				  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, hv, 0, &r->stats[f]));
	}
	return 0;
}

static void
plan_destroy(struct renderer *r)
{
	gpumem_finish(&r->gm);
}

static int
memory_create(struct renderer *r)
{
	return gpumem_allocate(&r->gm);
}

static int
accel_step_create(struct renderer *r)
{
	if (r->tracer == GPU_TRACER_PIPELINE)
		return accel_create(&r->ac, r->g, &r->gm);
	return bvhaccel_create(&r->bv, r->g, &r->gm);
}

static void
accel_step_destroy(struct renderer *r)
{
	if (r->tracer == GPU_TRACER_PIPELINE)
		accel_destroy(&r->ac, r->g);
	else
		bvhaccel_destroy(&r->bv, r->g);
}

/* >>commands */
static int
commands_create(struct renderer *r)
{
	struct gpu *g = r->g;
	VkCommandPoolCreateInfo pci = {VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
	pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
	pci.queueFamilyIndex = g->queue_family;
	VK_CHECK(vkCreateCommandPool(g->device, &pci, &g->alloc, &r->cmd_pool));
	VkCommandBufferAllocateInfo ai = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
	ai.commandPool = r->cmd_pool;
	ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
	ai.commandBufferCount = FRAME_LAG;
	VK_CHECK(vkAllocateCommandBuffers(g->device, &ai, r->cmds));
	for (uint32_t f = 0; f < FRAME_LAG; f++) {
		VkFenceCreateInfo fci = {VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
		VK_CHECK(vkCreateFence(g->device, &fci, &g->alloc, &r->fences[f]));
	}
	VkQueryPoolCreateInfo qci = {VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
	qci.queryType = VK_QUERY_TYPE_TIMESTAMP;
	qci.queryCount = FRAME_LAG * TIMESTAMPS_PER_SLOT;
	VK_CHECK(vkCreateQueryPool(g->device, &qci, &g->alloc, &r->queries));
	return 0;
}

static void
commands_destroy(struct renderer *r)
{
	struct gpu *g = r->g;
	vkDestroyQueryPool(g->device, r->queries, &g->alloc);
	for (uint32_t f = FRAME_LAG; f-- > 0;)
		vkDestroyFence(g->device, r->fences[f], &g->alloc);
	vkDestroyCommandPool(g->device, r->cmd_pool, &g->alloc);
}

/* >>upload: geometry, then BLAS builds, the BVH and image layouts; once,
 * in two submissions (gpumem's GEOMETRY and UPLOAD steps): the BVH staging
 * buffer may share the geometry staging buffer's memory */
static int
upload_create(struct renderer *r)
{
	VkCommandBuffer cmd;
	TRY(gpu_begin_once(r->g, r->cmd_pool, &cmd));
	geom_upload(&r->geo, &r->gm, cmd);
	TRY(gpu_end_once(r->g, r->cmd_pool, cmd));
	TRY(gpu_begin_once(r->g, r->cmd_pool, &cmd));
	if (r->tracer == GPU_TRACER_PIPELINE)
		accel_build_blas(&r->ac, r->g, &r->gm, &r->geo, cmd);
	bvhaccel_upload(&r->bv, &r->gm, cmd);
	for (uint32_t i = 0; i < r->gm.count; i++) {
		struct gpumem_res *res = gpumem_get(&r->gm, i);
		/* depth: the render pass's; shared images: gpumem_acquire's, every
		 * frame; dropped ones have no memory */
		if (res->is_image && res->format != VK_FORMAT_D32_SFLOAT && !res->shared && !res->dropped)
			vkutil_image_barrier(cmd, res->image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL,
					     VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
					     VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
	}
	return gpu_end_once(r->g, r->cmd_pool, cmd);
}

/* >>descriptors: one layout for the path tracer and resolve (shared.h's B_*) */
static const VkDescriptorType binding_types[B_COUNT] = {
	[B_TLAS] = VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR,
	[B_FRAME] = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
	[B_INSTANCES] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[B_MATERIALS] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[B_POSITIONS] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[B_NORMALS] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[B_INDICES] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[B_RADIANCE] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_ACCUM] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_ACCUM_C] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_OUTPUT] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_RESOLVED] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_STATS] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[B_LIGHTS] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[B_RADIANCE_IND] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_GB_DEPTH] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_GB_NORMAL] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_RESOLVE_IN] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_GB_ID] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_GB_GM] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_BVH_NODES] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[B_BVH_TRIS] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[B_GRAD_SAMPLES] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_GRAD_SRC] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_GRAD_SRC_PREV] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_GRAD_SEED] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_GRAD_SEED_PREV] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_GRAD] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_GRAD_PING] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_GRAD_PONG] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_GRAD_ALPHA] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[B_TX_INSTANCES] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[B_TX_MATERIALS] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[B_TX_POSITIONS] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[B_TX_NORMALS] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[B_TX_INDICES] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
};

/* The table for r's tracer: the compute tracer's top level is a buffer;
 * with texel loads (bvhaccel.h) the BVH and B_TX_* are texel buffers. */
static void
tracer_types(const struct renderer *r, VkDescriptorType out[B_COUNT])
{
	memcpy(out, binding_types, sizeof(binding_types));
	if (r->tracer == GPU_TRACER_COMPUTE)
		out[B_TLAS] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
	if (r->tracer == GPU_TRACER_COMPUTE && r->bv.texels) {
		static const uint32_t texel_bindings[] = {B_BVH_NODES,    B_BVH_TRIS,     B_TX_INSTANCES, B_TX_MATERIALS,
							  B_TX_POSITIONS, B_TX_NORMALS, B_TX_INDICES};
		for (size_t i = 0; i < ARRAY_SIZE(texel_bindings); i++)
			out[texel_bindings[i]] = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
	}
}

/* Slot f's set: what each binding points at. */
static void
set_write(struct renderer *r, uint32_t f)
{
	uint32_t p = (f + 1) % FRAME_LAG; /* the previous frame's slot */
	const uint32_t res_of[B_COUNT] = {
		[B_FRAME] = r->uniforms[f],       [B_INSTANCES] = r->geo.instances[f],
		[B_MATERIALS] = r->geo.materials[f], [B_POSITIONS] = r->geo.positions,
		[B_NORMALS] = r->geo.normals,     [B_INDICES] = r->geo.indices,
		[B_RADIANCE] = r->radiance,       [B_ACCUM] = r->accum,
		[B_ACCUM_C] = r->accum_c,         [B_OUTPUT] = r->output,
		[B_RESOLVED] = r->resolved,       [B_STATS] = r->stats[f],
		[B_LIGHTS] = r->geo.lights[f],      [B_RADIANCE_IND] = r->radiance_ind,
		[B_GB_DEPTH] = r->gb.depth[GB_NEW], [B_GB_NORMAL] = r->gb.normal[GB_NEW],
		[B_GB_ID] = r->gb.id[GB_NEW],     [B_GB_GM] = r->gb.gm,
		[B_RESOLVE_IN] = r->resolve_in,
		[B_TLAS] = r->bv.top[f],          [B_BVH_NODES] = r->bv.nodes,
		[B_BVH_TRIS] = r->bv.tris,
		[B_GRAD_SAMPLES] = r->ag.samples, [B_GRAD] = r->ag.raw,
		[B_GRAD_SRC] = r->ag.src[f],      [B_GRAD_SRC_PREV] = r->ag.src[p],
		[B_GRAD_SEED] = r->ag.seed[f],    [B_GRAD_SEED_PREV] = r->ag.seed[p],
		[B_GRAD_PING] = r->ag.ping[0],    [B_GRAD_PONG] = r->ag.ping[1],
		[B_GRAD_ALPHA] = r->ag.alpha,
		[B_TX_INSTANCES] = r->geo.instances[f], [B_TX_MATERIALS] = r->geo.materials[f],
		[B_TX_POSITIONS] = r->geo.positions, [B_TX_NORMALS] = r->geo.normals,
		[B_TX_INDICES] = r->geo.indices,
	};
	VkDescriptorType types[B_COUNT];
	tracer_types(r, types);
	bool rt = r->tracer == GPU_TRACER_PIPELINE;
	const struct bvhaccel *bv = &r->bv;
	VkBufferView texel[B_COUNT] = {
		[B_BVH_NODES] = bv->node_view,           [B_BVH_TRIS] = bv->tri_view,
		[B_TX_INSTANCES] = bv->instance_view[f], [B_TX_MATERIALS] = bv->material_view[f],
		[B_TX_POSITIONS] = bv->position_view,    [B_TX_NORMALS] = bv->normal_view,
		[B_TX_INDICES] = bv->index_view,
	};
	vkutil_set_write_res(r->g, &r->gm, r->sets[f], types, B_COUNT, res_of, rt ? r->ac.tlas[f] : VK_NULL_HANDLE,
			     texel);
}

static int
descriptors_create(struct renderer *r)
{
	struct gpu *g = r->g;
	const VkShaderStageFlags rt_stages = VK_SHADER_STAGE_RAYGEN_BIT_KHR | VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR |
					     VK_SHADER_STAGE_MISS_BIT_KHR;
	bool rt = r->tracer == GPU_TRACER_PIPELINE;
	const VkShaderStageFlags stages = VK_SHADER_STAGE_COMPUTE_BIT | (rt ? rt_stages : 0);
	VkDescriptorType types[B_COUNT];
	tracer_types(r, types);
	TRY(vkutil_set_layout_create(g, types, B_COUNT, stages, &r->set_layout));
	/* push constants: the resolve pass's, then the tracer's (TracePush):
	 * disjoint ranges, each stage pushes its own; the compute tracer is a
	 * compute stage too, and one stage takes one range */
	const VkPushConstantRange pc[2] = {
		{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(struct ResolvePush) + (rt ? 0 : sizeof(struct TracePush))},
		{VK_SHADER_STAGE_RAYGEN_BIT_KHR, sizeof(struct ResolvePush), sizeof(struct TracePush)},
	};
	VkPipelineLayoutCreateInfo lci = {VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
	lci.setLayoutCount = 1;
	lci.pSetLayouts = &r->set_layout;
	lci.pushConstantRangeCount = rt ? 2 : 1;
	lci.pPushConstantRanges = pc;
	VK_CHECK(vkCreatePipelineLayout(g->device, &lci, &g->alloc, &r->layout));
	TRY(vkutil_pool_create(g, types, B_COUNT, FRAME_LAG, &r->pool));
	TRY(vkutil_sets_allocate(g, r->pool, r->set_layout, FRAME_LAG, r->sets));
	for (uint32_t f = 0; f < FRAME_LAG; f++)
		set_write(r, f);
	return 0;
}

static void
descriptors_destroy(struct renderer *r)
{
	vkutil_layouts_destroy(r->g, &r->pool, &r->layout, &r->set_layout);
}

/* >>pipelines, specialized on the scene's features */
static int
pipelines_create(struct renderer *r)
{
	struct gpu *g = r->g;
	struct pt_variant v = {
		.mirrors = r->o.force_general || r->features.mirrors,
		.emissive = r->o.force_general || r->features.emissive,
		.russian_roulette = r->o.russian_roulette,
		.count_rays = r->o.count_rays,
		.nee = r->o.nee && r->geo.light_count > 0,
		.gbuffer = r->gb.traced,
		.gradients = r->ag.enabled,
		.tracer = r->tracer,
		/* one stack for the top level, one for the tree of the instance entered */
		.stack = r->bv.top_depth > r->bv.bvh.depth ? r->bv.top_depth : r->bv.bvh.depth,
		.world_root = bvhaccel_world_root(&r->bv),
		.texels = r->bv.texels,
	};
	TRY(pt_create(&r->pt, g, &r->gm, r->layout, &v));
	TRY(vkutil_compute_pipeline(g, "resolve_comp", r->layout, NULL, &r->resolve_pipeline));
	return grad_create(&r->ag, g, r->layout);
}

static void
pipelines_destroy(struct renderer *r)
{
	grad_destroy(&r->ag, r->g);
	vkutil_pipeline_destroy(r->g, &r->resolve_pipeline);
	pt_destroy(&r->pt, r->g);
}

/* >>SVGF: G-buffer raster and filter pipelines */
static int
svgf_step_create(struct renderer *r)
{
	TRY(gbuffer_create(&r->gb, r->g, &r->gm, &r->geo, r->uniforms));
	const uint32_t radiance[SVGF_MAX_CHANNELS] = {r->radiance, r->radiance_ind};
	TRY(svgf_create(&r->sv, r->g, &r->gm, &r->gb, &r->geo, radiance, r->ag.alpha, r->uniforms));
	return taa_create(&r->taa, r->g, &r->gm, &r->gb, &r->geo, r->sv.remodulated, r->resolve_in, r->uniforms);
}

static void
svgf_step_destroy(struct renderer *r)
{
	taa_destroy(&r->taa, r->g);
	svgf_destroy(&r->sv, r->g);
	gbuffer_destroy(&r->gb, r->g);
}

/* Init walks this forwards, teardown backwards. Each step needs the ones
 * above it: accel objects need memory, descriptors need the TLAS handles.
 * A destroy takes a partly made step (it skips null handles), so a step
 * that fails is undone like the ones before it. fail_code: what a failure
 * there exits with, for the test hook (err_init_step). */
static const struct init_step {
	const char *name;
	int (*create)(struct renderer *r);
	void (*destroy)(struct renderer *r);
	int fail_code;
} init_steps[] = {
	{"plan", plan_create, plan_destroy, FAUST_EXIT_MEMORY},
	{"memory", memory_create, NULL, FAUST_EXIT_MEMORY},
	{"acceleration structures", accel_step_create, accel_step_destroy, FAUST_EXIT_VULKAN},
	{"commands", commands_create, commands_destroy, FAUST_EXIT_VULKAN},
	{"upload", upload_create, NULL, FAUST_EXIT_VULKAN},
	{"descriptors", descriptors_create, descriptors_destroy, FAUST_EXIT_VULKAN},
	{"pipelines", pipelines_create, pipelines_destroy, FAUST_EXIT_VULKAN},
	{"svgf", svgf_step_create, svgf_step_destroy, FAUST_EXIT_VULKAN},
};

/* What renderer_create and renderer_plan_only start from. */
static void
fields_init(struct renderer *r, struct gpu *g, struct mem *mem, const struct scene *s,
	    const struct render_options *o)
{
	memset(r, 0, sizeof(*r));
	r->g = g;
	r->mem = mem;
	r->scene = s;
	r->o = *o;
	scene_features_of(s, &r->features);
}

int
renderer_create(struct renderer *r, struct gpu *g, struct mem *mem, const struct scene *s,
		const struct render_options *o)
{
	fields_init(r, g, mem, s, o);
	/* what would render nothing, or NaN, is refused before anything exists */
	TRY(scene_check_fov(s, o->height));
	TRY(scene_check_motion(s, o->time_end));
	for (uint32_t i = 0; i < ARRAY_SIZE(init_steps); i++) {
		int st = init_steps[i].create(r);
		if (st == 0)
			st = err_init_step(init_steps[i].name, init_steps[i].fail_code);
		r->init_done = i + 1; /* a failed step is undone too */
		if (st != 0) {
			renderer_destroy(r);
			return st;
		}
	}
	return 0;
}

void
renderer_restart(struct renderer *r, uint32_t seed)
{
	r->o.seed = seed;
	r->accumulated = 0;
	svgf_reset(&r->sv);
	taa_reset(&r->taa);
	grad_reset(&r->ag);
}

size_t
renderer_frame_scratch(const struct renderer *r)
{
	return r->bv.enabled ? bvh_top_scratch(r->bv.leaves) : 0;
}

void
renderer_destroy(struct renderer *r)
{
	if (r->g && r->g->device)
		vkDeviceWaitIdle(r->g->device);
	/* every child object goes before the device does (gpu_destroy) */
	for (uint32_t i = r->init_done; i-- > 0;)
		if (init_steps[i].destroy)
			init_steps[i].destroy(r);
	r->init_done = 0;
}

/* >>plan only (memreport): init_steps[0] alone, then the layout */
int
renderer_plan_only(struct renderer *r, struct gpu *g, struct mem *mem, const struct scene *s,
		   const struct render_options *o)
{
	fields_init(r, g, mem, s, o);
	int st = plan_create(r);
	if (st != 0) {
		plan_destroy(r); /* gpumem_finish takes a partial plan */
		return st;
	}
	r->init_done = 1; /* renderer_destroy runs init_steps[0].destroy: plan_destroy */
	gpumem_layout(&r->gm);
	return 0;
}

/* >>frame */
/* moved: whether any instance moved since prev_t (geom_write_instances) */
static void
write_uniforms(struct renderer *r, uint32_t slot, double t, double prev_t, bool moved)
{
	struct FrameUniforms *u = gpumem_get(&r->gm, r->uniforms[slot])->map;
	memset(u, 0, sizeof(*u));
	const struct scene_camera *c = &r->scene->camera;
	float aspect = (float)r->o.width / (float)r->o.height;
	mat4 view, proj, vp, pview, pvp, inv;
	vec3 pos, tgt, up;
	scene_camera_at(c, t, pos, tgt);
	scene_camera_up(c, pos, tgt, up);
	glm_lookat_rh(pos, tgt, up, view);
	glm_perspective_rh_zo(glm_rad(c->fov_y_deg), aspect, 0.01f, 1000.0f, proj);
	proj[1][1] = -proj[1][1]; /* Vulkan's clip space has y down */
	glm_mat4_mul(proj, view, vp);
	vec3 ppos, ptgt, pup;
	scene_camera_at(c, prev_t, ppos, ptgt);
	scene_camera_up(c, ppos, ptgt, pup);
	glm_lookat_rh(ppos, ptgt, pup, pview);
	glm_mat4_mul(proj, pview, pvp);
	memcpy(u->view, view, sizeof(mat4));
	memcpy(u->proj, proj, sizeof(mat4));
	glm_mat4_inv(view, inv);
	memcpy(u->view_inv, inv, sizeof(mat4));
	glm_mat4_inv(proj, inv);
	memcpy(u->proj_inv, inv, sizeof(mat4));
	bool still_camera = true; /* the same values: the motion shader's projections would agree */
	for (int k = 0; k < 4; k++)
		still_camera = still_camera && glm_vec4_eqv(vp[k], pvp[k]);
	memcpy(u->view_proj, vp, sizeof(mat4));
	memcpy(u->prev_view_proj, pvp, sizeof(mat4));
	memcpy(u->camera_pos, pos, sizeof(vec3));
	u->camera_pos[3] = (float)fmod(t, 65536.0);
	u->frame[0] = (uint32_t)r->frame;
	u->frame[1] = r->o.seed;
	u->frame[2] = r->o.spp;
	u->frame[3] = r->o.bounces;
	u->size[0] = r->o.width;
	u->size[1] = r->o.height;
	u->size[2] = (r->accumulated == 0 ? FRAME_FLAG_ACCUM_RESET : 0) |
		     (r->o.accumulate_naive ? FRAME_FLAG_ACCUM_NAIVE : 0) |
		     (r->o.mode != SVGF_MODE_RAW ? FRAME_FLAG_DEMODULATE : 0) |
		     (split_lighting(r) ? FRAME_FLAG_SPLIT : 0) | filter_flags(r) |
		     (still_camera ? FRAME_FLAG_STILL_CAMERA : 0) |
		     (moved ? 0 : FRAME_FLAG_STILL_INSTANCES);
	u->size[3] = r->accumulated;
	u->params[0] = r->o.exposure;
}

/* Between passes: what the src stages wrote (shader or transfer writes) before
 * the dst stages read or write it (ray tracing, compute, fragment shaders;
 * transfer reads for the readback). */
static void
pass_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkPipelineStageFlags dst)
{
	const VkPipelineStageFlags shaders = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT |
					     VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR |
					     VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
	vkutil_barrier(cmd, src, (src & shaders) ? VK_ACCESS_SHADER_WRITE_BIT : VK_ACCESS_TRANSFER_WRITE_BIT, dst,
		       ((dst & shaders) ? VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT : 0) |
			       ((dst & VK_PIPELINE_STAGE_TRANSFER_BIT) ? VK_ACCESS_TRANSFER_READ_BIT : 0));
}

/* Waits for slot's previous frame and takes its timestamps. */
static int
wait_slot(struct renderer *r, uint32_t slot)
{
	struct gpu *g = r->g;
	if (!r->slot_pending[slot])
		return 0;
	VK_CHECK(vkWaitForFences(g->device, 1, &r->fences[slot], VK_TRUE, UINT64_MAX));
	VK_CHECK(vkResetFences(g->device, 1, &r->fences[slot]));
	r->slot_pending[slot] = false;
	r->last_rays = ((const uint32_t *)gpumem_get(&r->gm, r->stats[slot])->map)[0];
	uint64_t ts[TIMESTAMPS_PER_SLOT];
	VkResult res = vkGetQueryPoolResults(g->device, r->queries, slot * TIMESTAMPS_PER_SLOT, TIMESTAMPS_PER_SLOT,
					     sizeof(ts), ts, sizeof(uint64_t), VK_QUERY_RESULT_64_BIT);
	if (res == VK_SUCCESS) {
		double period_ms = (double)g->props.limits.timestampPeriod * 1e-6;
		for (uint32_t i = 0; i < RENDER_TIMER_COUNT; i++)
			r->last_ms[i] = (double)(ts[i + 1] - ts[i]) * period_ms;
		r->timing_ready = true;
	} else if (res != VK_NOT_READY) {
		VK_CHECK(res);
	}
	return 0;
}

/* >>split: a heavy frame's trace goes to the GPU in tiles of at most
 * RENDER_SUBMIT_S each, one submission a tile, waited for before the next:
 * a stop request (sig.h) is seen between two, so it waits for one tile, not
 * for a whole frame (SIGTERM within 2 s at any spp, bounces or size). What
 * a pixel costs: the last frame's average (its trace timestamps), moved
 * towards each tile's cost as the frame goes; before any frame, a bound on the segments
 * (spp x (bounces + 1), x2 with NEE) at a slow device's rate. Pixels vary
 * about the average and load on a shared machine stretches a tile, hence
 * a sixteenth of the 2 s. */
#define RENDER_SUBMIT_S 0.125
#define RENDER_PRIOR_CPU_S 2e-6   /* per bounded segment: lavapipe on 2 shared cores measured 1.1e-6 */
#define RENDER_MEASURE_MIN_PX 16
#define RENDER_PRIOR_GPU_S 1e-8   /* any GPU with ray tracing pipelines is faster than 1e8 a second */

/* FAUST_TEST_SUBMIT_S: another budget a submission (tests compare a frame
 * traced in tiles with one traced at once) */
static double
submit_budget(void)
{
	const char *env = getenv("FAUST_TEST_SUBMIT_S");
	double s = env ? strtod(env, NULL) : 0;
	return s > 0 ? s : RENDER_SUBMIT_S;
}

static double
seconds_per_pixel(const struct renderer *r)
{
	if (r->trace_s_per_px > 0)
		return r->trace_s_per_px;
	double segments = (double)r->o.spp * (r->o.bounces + 1.0) * (r->o.nee ? 2.0 : 1.0);
	return segments * (r->g->props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU ? RENDER_PRIOR_CPU_S
										: RENDER_PRIOR_GPU_S);
}

/* The tile of at most px pixels starting at pixel index `at` (row-major):
 * whole rows where a row fits, else part of one row. */
static void
next_tile(const struct renderer *r, uint64_t at, uint64_t px, uint32_t tile[4])
{
	uint32_t w = r->o.width, h = r->o.height;
	uint32_t y = (uint32_t)(at / w), x = (uint32_t)(at % w);
	if (x == 0 && px >= w) {
		uint64_t rows = px / w;
		tile[0] = 0, tile[1] = y, tile[2] = w;
		tile[3] = (uint32_t)(rows < h - y ? rows : h - y);
	} else {
		uint64_t n = px < w - x ? px : w - x;
		tile[0] = x, tile[1] = y, tile[2] = (uint32_t)(n ? n : 1), tile[3] = 1;
	}
}

/* Ends cmd, submits it and waits for it; begins it again. *s_per_px moves
 * halfway (geometrically) to the tile's cost, one slow or fast tile being
 * noise on a shared machine; tiles of a few pixels (the end of a row) say
 * more about the submission's overhead and are left out. Returns
 * FAUST_EXIT_STOPPED when a stop is asked. */
static int
submit_tile(struct renderer *r, uint32_t slot, VkCommandBuffer cmd, const uint32_t tile[4], double *s_per_px)
{
	struct gpu *g = r->g;
	VK_CHECK(vkEndCommandBuffer(cmd));
	VkSubmitInfo si = {VK_STRUCTURE_TYPE_SUBMIT_INFO};
	si.commandBufferCount = 1;
	si.pCommandBuffers = &cmd;
	double t0 = clock_now_s();
	VK_CHECK(vkQueueSubmit(g->queue, 1, &si, r->fences[slot]));
	VK_CHECK(vkWaitForFences(g->device, 1, &r->fences[slot], VK_TRUE, UINT64_MAX));
	VK_CHECK(vkResetFences(g->device, 1, &r->fences[slot]));
	double px = (double)tile[2] * tile[3];
	if (px >= RENDER_MEASURE_MIN_PX)
		*s_per_px = sqrt(*s_per_px * ((clock_now_s() - t0) / px));
	r->tiles_submitted++;
	if (sig_stop())
		return FAUST_EXIT_STOPPED;
	VK_CHECK(vkResetCommandBuffer(cmd, 0));
	VkCommandBufferBeginInfo bi = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
	bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
	VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
	return 0;
}

/* The trace of the whole image: one launch, or tiles each in its own
 * submission (all but the last submitted here; the last stays in cmd). */
static int
record_trace(struct renderer *r, uint32_t slot, VkCommandBuffer cmd)
{
	uint64_t total = (uint64_t)r->o.width * r->o.height;
	const double budget = r->o.trace_whole ? INFINITY : submit_budget();
	double s_per_px = seconds_per_pixel(r);
	double budget_px = budget / s_per_px;
	uint64_t px = budget_px >= (double)total ? total : budget_px < 1 ? 1 : (uint64_t)budget_px;
	if (px < total) /* the GPU to ourselves: no earlier frame in the way of the timing */
		for (uint32_t f = 0; f < FRAME_LAG; f++)
			TRY(wait_slot(r, f));
	for (uint64_t at = 0;;) {
		uint32_t tile[4];
		next_tile(r, at, px, tile);
		pt_record(&r->pt, r->g, cmd, r->layout, r->sets[slot], tile[0], tile[1], tile[2], tile[3],
			  r->bv.enabled ? bvhaccel_top_root(&r->bv, slot) : 0);
		at += (uint64_t)tile[2] * tile[3];
		if (at >= total)
			return 0;
		TRY(submit_tile(r, slot, cmd, tile, &s_per_px));
		double n = budget / s_per_px;
		px = n >= (double)(total - at) ? total - at : n < 1 ? 1 : (uint64_t)n;
	}
}

int
renderer_frame(struct renderer *r, double t, double prev_t)
{
	struct gpu *g = r->g;
	if (sig_stop())
		return FAUST_EXIT_STOPPED;
	uint32_t slot = (uint32_t)(r->frame % FRAME_LAG);
	TRY(wait_slot(r, slot));
	if (r->timing_ready && r->last_ms[RENDER_TIMER_TRACE] > 0) /* >>split: what a pixel costs */
		r->trace_s_per_px = r->last_ms[RENDER_TIMER_TRACE] * 1e-3 / ((double)r->o.width * r->o.height);
	arena_reset(&r->mem->frame);
	r->frame_t = t;
	bool moved = geom_write_instances(&r->geo, &r->gm, slot, t, prev_t);
	write_uniforms(r, slot, t, prev_t, moved);
	memset(gpumem_get(&r->gm, r->stats[slot])->map, 0, 4 * sizeof(uint32_t));
	geom_write_emission(&r->geo, &r->gm, slot, t);

	VkCommandBuffer cmd = r->cmds[slot];
	VK_CHECK(vkResetCommandBuffer(cmd, 0));
	VkCommandBufferBeginInfo bi = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
	bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
	VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
	uint32_t q0 = slot * TIMESTAMPS_PER_SLOT;
	vkCmdResetQueryPool(cmd, r->queries, q0, TIMESTAMPS_PER_SLOT);
	vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, r->queries, q0);

	gpumem_acquire(&r->gm, cmd, GPUMEM_STEP_TLAS);
	bool rt = r->tracer == GPU_TRACER_PIPELINE;
	if (rt)
		accel_record_tlas(&r->ac, g, &r->gm, &r->geo, slot, t, cmd);
	else
		bvhaccel_record_top(&r->bv, &r->gm, r->scene, slot, t, &r->mem->frame, cmd); /* built on the host */
	vkCmdWriteTimestamp(cmd, rt ? VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR : VK_PIPELINE_STAGE_TRANSFER_BIT,
			    r->queries,
			    q0 + 1 + RENDER_TIMER_TLAS);

	gpumem_acquire(&r->gm, cmd, GPUMEM_STEP_GBUFFER);
	gbuffer_record(&r->gb, cmd, slot, r->scene); /* >>SVGF */
	vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_ALL_GRAPHICS_BIT, r->queries, q0 + 1 + RENDER_TIMER_GBUFFER);

	/* >>temporal gradients: the last frame's samples, projected into this G-buffer */
	gpumem_acquire(&r->gm, cmd, GPUMEM_STEP_GRADPROJ);
	if (r->ag.enabled)
		pass_barrier(cmd, VK_PIPELINE_STAGE_ALL_GRAPHICS_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
	grad_record_project(&r->ag, &r->gm, cmd, r->layout, r->sets[slot]);
	vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, r->queries, q0 + 1 + RENDER_TIMER_GRADPROJ);

	/* the previous frame's resolve may still read the radiance image */
	const VkPipelineStageFlags trace = rt ? VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR
					      : VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
	pass_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, trace);
	gpumem_acquire(&r->gm, cmd, GPUMEM_STEP_TRACE);
	if (r->sv.test_map)
		svgf_record_test_upload(&r->sv, &r->gm, cmd, r->radiance);
	else
		TRY(record_trace(r, slot, cmd));
	vkCmdWriteTimestamp(cmd, trace, r->queries,
			    q0 + 1 + RENDER_TIMER_TRACE);

	pass_barrier(cmd, trace, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
	gpumem_acquire(&r->gm, cmd, GPUMEM_STEP_GRADIENT);
	grad_record_filter(&r->ag, cmd, r->layout, r->sets[slot]); /* >>temporal gradients: lambda */
	vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, r->queries, q0 + 1 + RENDER_TIMER_GRADIENT);
	if (r->ag.enabled)
		pass_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
	/* >>SVGF: temporal, variance, a-trous, remodulate (timestamps only in raw mode) */
	const uint32_t sv_ts[SVGF_TIMER_COUNT] = {q0 + 1 + RENDER_TIMER_TEMPORAL, q0 + 1 + RENDER_TIMER_VARIANCE,
						  q0 + 1 + RENDER_TIMER_ATROUS, q0 + 1 + RENDER_TIMER_REMODULATE};
	svgf_record(&r->sv, cmd, slot, r->queries, sv_ts);
	if (r->taa.enabled) {
		gpumem_acquire(&r->gm, cmd, GPUMEM_STEP_TAA);
		pass_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
		taa_record(&r->taa, &r->gm, cmd, slot);
	}
	vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, r->queries, q0 + 1 + RENDER_TIMER_TAA);
	gpumem_acquire(&r->gm, cmd, GPUMEM_STEP_RESOLVE);
	pass_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
	const struct ResolvePush push = {{r->o.accumulate ? 1u : 0u, r->o.no_readback ? 0u : 1u, 0, 0}};
	vkutil_dispatch(cmd, r->resolve_pipeline, r->layout, r->sets[slot], &push, sizeof(push), r->o.width,
			r->o.height);
	vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, r->queries, q0 + 1 + RENDER_TIMER_RESOLVE);
	pass_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
			   VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT);
	VK_CHECK(vkEndCommandBuffer(cmd));

	VkSubmitInfo si = {VK_STRUCTURE_TYPE_SUBMIT_INFO};
	si.commandBufferCount = 1;
	si.pCommandBuffers = &cmd;
	VK_CHECK(vkQueueSubmit(g->queue, 1, &si, r->fences[slot]));
	r->slot_pending[slot] = true;
	r->frame++;
	if (r->o.accumulate)
		r->accumulated++;
	return 0;
}

static void
copy_image(VkCommandBuffer cmd, struct gpumem_res *img, struct gpumem_res *buf)
{
	vkutil_copy_image_to_buffer(cmd, img->image, buf->buffer, img->width, img->height);
	vkutil_buffer_barrier(cmd, buf->buffer, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
			      VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
}

/* Waits for every frame, then copies ldr_image (if not UINT32_MAX) and
 * hdr_image to the readback buffers, for the host to read. */
static int
read_images(struct renderer *r, uint32_t ldr_image, uint32_t hdr_image)
{
	if (r->o.no_readback)
		return err_fail(FAUST_EXIT_USAGE, "renderer: this plan has no readback buffers (render_options.no_readback)");
	for (uint32_t f = 0; f < FRAME_LAG; f++)
		TRY(wait_slot(r, f));
	VkCommandBuffer cmd;
	TRY(gpu_begin_once(r->g, r->cmd_pool, &cmd));
	pass_barrier(cmd, r->g->trace_stages,
			   VK_PIPELINE_STAGE_TRANSFER_BIT);
	if (ldr_image != UINT32_MAX)
		copy_image(cmd, gpumem_get(&r->gm, ldr_image), gpumem_get(&r->gm, r->readback_ldr));
	copy_image(cmd, gpumem_get(&r->gm, hdr_image), gpumem_get(&r->gm, r->readback_hdr));
	return gpu_end_once(r->g, r->cmd_pool, cmd);
}

int
renderer_read(struct renderer *r, const uint8_t **ldr, const float **hdr)
{
	TRY(read_images(r, r->output, r->resolved));
	if (ldr)
		*ldr = gpumem_get(&r->gm, r->readback_ldr)->map;
	if (hdr)
		*hdr = gpumem_get(&r->gm, r->readback_hdr)->map;
	return 0;
}

int
renderer_read_radiance(struct renderer *r, const float **hdr)
{
	TRY(read_images(r, UINT32_MAX, r->resolve_in));
	*hdr = gpumem_get(&r->gm, r->readback_hdr)->map;
	return 0;
}
