/* gbuffer.c: the G-buffer raster pass (see gbuffer.h). */
#include "gbuffer.h"

#include "err.h"
#include "shared.h"
#include "vkutil.h"

#include <string.h>

/* The raster pass's colour attachments, in gbuffer.frag's output order. */
enum { GB_ATT_DEPTH, GB_ATT_NORMAL, GB_ATT_ID, GB_ATT_GM, GB_COLOR_COUNT };

/* What each G-buffer image must hold decides its format (memreport shows why). */
#define GB_WHY_DEPTH "linear depth: the 1% reprojection test and the 1e-3 a-trous floor at 1000 units need fp32"
#define GB_WHY_NORMAL "octahedral normal, 2 x 16-bit snorm: within 6.5e-5 rad (Cigolle et al. 2014)"
#define GB_WHY_ID16 "(instance + 1) x 2 + back side (albedo, emission: its material): fewer than 32768 instances fit 16 bits"
#define GB_WHY_ID32 "(instance + 1) x 2 + back side (albedo, emission: its material): 32768 instances or more need 32 bits"
#define GB_WHY_GRAD "the depth's screen gradient: half holds 6e-8..65504 at 11 bits (the motion is derived from depth and id)"

VkFormat
gbuffer_id_format(uint32_t instances)
{
	return instances < GB_ID16_INSTANCES ? VK_FORMAT_R16_UINT : VK_FORMAT_R32_UINT;
}

int
gbuffer_plan(struct gbuffer *gb, struct gpumem *m, bool enabled, bool traced, bool projected, uint32_t w,
	     uint32_t h, uint32_t instances)
{
	memset(gb, 0, sizeof(*gb));
	gb->enabled = enabled;
	gb->traced = enabled && traced;
	gb->width = w;
	gb->height = h;
	gb->id_format = gbuffer_id_format(instances);
	/* the raster pass's targets need attachment use; traced, the path
	 * tracer stores them; the kept ones are copies */
	const VkImageUsageFlags use = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
				      VK_IMAGE_USAGE_TRANSFER_DST_BIT | (gb->traced ? 0 : VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT);
	uint32_t n = enabled ? GB_SURFACES : 1, gw = enabled ? w : 1, gh = enabled ? h : 1;
	static const char *const which[GB_SURFACES] = {[GB_NEW] = "", [GB_KEPT] = " (kept)"};
	for (uint32_t f = 0; f < n; f++) {
		/* raw mode: 1x1 stand-ins keep pt.rgen's bindings valid */
		char name[GPUMEM_NAME_MAX];
		snprintf(name, sizeof(name), "G-buffer depth%s", which[f]);
		TRY(gpumem_image(m, name, GPUMEM_PASS_GBUFFER, VK_FORMAT_R32_SFLOAT, gw, gh, use, &gb->depth[f]));
		gpumem_why(m, gb->depth[f], GB_WHY_DEPTH);
		snprintf(name, sizeof(name), "G-buffer normal%s", which[f]);
		TRY(gpumem_image(m, name, GPUMEM_PASS_GBUFFER, VK_FORMAT_R16G16_SNORM, gw, gh, use, &gb->normal[f]));
		gpumem_why(m, gb->normal[f], GB_WHY_NORMAL);
		snprintf(name, sizeof(name), "G-buffer id%s", which[f]);
		TRY(gpumem_image(m, name, GPUMEM_PASS_GBUFFER, gb->id_format, gw, gh, use, &gb->id[f]));
		gpumem_why(m, gb->id[f], gb->id_format == VK_FORMAT_R16_UINT ? GB_WHY_ID16 : GB_WHY_ID32);
	}
	for (uint32_t f = n; f < GB_SURFACES; f++) {
		gb->depth[f] = gb->depth[0];
		gb->normal[f] = gb->normal[0];
		gb->id[f] = gb->id[0];
	}
	TRY(gpumem_image(m, "G-buffer depth gradient", GPUMEM_PASS_GBUFFER, VK_FORMAT_R16_SFLOAT, gw, gh, use, &gb->gm));
	gpumem_why(m, gb->gm, GB_WHY_GRAD);
	if (!enabled)
		return 0;
	/* this frame's surface: written by the raster pass or the path tracer
	 * (which reads the id: demodulation), read by the gradients'
	 * projection and the temporal pass, then copied over the kept one
	 * (svgf_record), which the later passes read and the next frame's
	 * temporal pass as the previous surface; the gradient is not kept.
	 * Traced with gradients, the projection reads them before the
	 * tracer writes them: the last frame's, so across frames. */
	const uint32_t written = gb->traced ? GPUMEM_AT_TRACE : GPUMEM_AT_GBUFFER;
	const uint32_t proj = projected ? GPUMEM_AT_GRADPROJ : 0;
	bool across = projected && gb->traced;
	const uint32_t read_new = proj | GPUMEM_AT_TRACE | GPUMEM_AT_TEMPORAL;
	const uint32_t read_kept =
		GPUMEM_AT_TEMPORAL | GPUMEM_AT_VARIANCE | GPUMEM_AT_ATROUS | GPUMEM_AT_REMODULATE | GPUMEM_AT_TAA;
	for (uint32_t f = 0; f < GB_SURFACES; f++) {
		const uint32_t ids[3] = {gb->depth[f], gb->normal[f], gb->id[f]};
		for (uint32_t i = 0; i < 3; i++)
			if (f == GB_NEW)
				gpumem_use(m, ids[i], written, read_new, across);
			else
				gpumem_use(m, ids[i], GPUMEM_AT_TEMPORAL, read_kept, true);
	}
	gpumem_use(m, gb->gm, written, proj | GPUMEM_AT_TEMPORAL | GPUMEM_AT_VARIANCE | GPUMEM_AT_ATROUS, across);
	if (gb->traced)
		return 0; /* pt.rgen writes the images: no raster, no depth buffer */
	TRY(gpumem_image(m, "G-buffer depth D32", GPUMEM_PASS_GBUFFER, VK_FORMAT_D32_SFLOAT, w, h,
			 VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, &gb->zbuffer));
	gpumem_why(m, gb->zbuffer, "the raster pass's depth test");
	gpumem_use(m, gb->zbuffer, GPUMEM_AT_GBUFFER, GPUMEM_AT_GBUFFER, false);
	return 0;
}

static int
render_pass_create(struct gbuffer *gb, struct gpu *g, struct gpumem *m)
{
	const VkFormat formats[GB_COLOR_COUNT] = {
		[GB_ATT_DEPTH] = VK_FORMAT_R32_SFLOAT,           [GB_ATT_NORMAL] = VK_FORMAT_R16G16_SNORM,
		[GB_ATT_ID] = gb->id_format,                     [GB_ATT_GM] = VK_FORMAT_R16_SFLOAT,
	};
	VkAttachmentDescription ad[GB_COLOR_COUNT + 1];
	VkAttachmentReference cref[GB_COLOR_COUNT];
	for (uint32_t i = 0; i < GB_COLOR_COUNT; i++) {
		/* GENERAL throughout: the images are storage images everywhere else */
		ad[i] = (VkAttachmentDescription){0,
						  formats[i],
						  VK_SAMPLE_COUNT_1_BIT,
						  VK_ATTACHMENT_LOAD_OP_CLEAR,
						  VK_ATTACHMENT_STORE_OP_STORE,
						  VK_ATTACHMENT_LOAD_OP_DONT_CARE,
						  VK_ATTACHMENT_STORE_OP_DONT_CARE,
						  VK_IMAGE_LAYOUT_GENERAL,
						  VK_IMAGE_LAYOUT_GENERAL};
		cref[i] = (VkAttachmentReference){i, VK_IMAGE_LAYOUT_GENERAL};
	}
	ad[GB_COLOR_COUNT] = (VkAttachmentDescription){0,
						       VK_FORMAT_D32_SFLOAT,
						       VK_SAMPLE_COUNT_1_BIT,
						       VK_ATTACHMENT_LOAD_OP_CLEAR,
						       VK_ATTACHMENT_STORE_OP_DONT_CARE,
						       VK_ATTACHMENT_LOAD_OP_DONT_CARE,
						       VK_ATTACHMENT_STORE_OP_DONT_CARE,
						       VK_IMAGE_LAYOUT_UNDEFINED,
						       VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
	VkAttachmentReference dref = {GB_COLOR_COUNT, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
	VkSubpassDescription sp = {0};
	sp.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
	sp.colorAttachmentCount = GB_COLOR_COUNT;
	sp.pColorAttachments = cref;
	sp.pDepthStencilAttachment = &dref;
	const VkPipelineStageFlags shaders = g->trace_stages; /* compute, and ray tracing where enabled */
	const VkPipelineStageFlags att = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
					 VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
					 VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
	VkSubpassDependency dep[2] = {
		/* the previous frame's passes read (and the readback copies) these images */
		{VK_SUBPASS_EXTERNAL, 0, shaders | VK_PIPELINE_STAGE_TRANSFER_BIT, att,
		 VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT,
		 VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
			 VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT,
		 0},
		{0, VK_SUBPASS_EXTERNAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
		 shaders | VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
		 VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT, 0},
	};
	VkRenderPassCreateInfo ci = {VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
	ci.attachmentCount = GB_COLOR_COUNT + 1;
	ci.pAttachments = ad;
	ci.subpassCount = 1;
	ci.pSubpasses = &sp;
	ci.dependencyCount = 2;
	ci.pDependencies = dep;
	VK_CHECK(vkCreateRenderPass(g->device, &ci, &g->alloc, &gb->pass));
	VkImageView views[GB_COLOR_COUNT + 1] = {
		[GB_ATT_DEPTH] = gpumem_get(m, gb->depth[GB_NEW])->view,
		[GB_ATT_NORMAL] = gpumem_get(m, gb->normal[GB_NEW])->view,
		[GB_ATT_ID] = gpumem_get(m, gb->id[GB_NEW])->view,
		[GB_ATT_GM] = gpumem_get(m, gb->gm)->view,
		[GB_COLOR_COUNT] = gpumem_get(m, gb->zbuffer)->view,
	};
	VkFramebufferCreateInfo fci = {VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
	fci.renderPass = gb->pass;
	fci.attachmentCount = GB_COLOR_COUNT + 1;
	fci.pAttachments = views;
	fci.width = gb->width;
	fci.height = gb->height;
	fci.layers = 1;
	VK_CHECK(vkCreateFramebuffer(g->device, &fci, &g->alloc, &gb->fb));
	return 0;
}

static const VkDescriptorType binding_types[GB_B_COUNT] = {
	[GB_B_FRAME] = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,     [GB_B_INSTANCES] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[GB_B_MATERIALS] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, [GB_B_POSITIONS] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[GB_B_NORMALS] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,   [GB_B_INDICES] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
};

static int
descriptors_create(struct gbuffer *gb, struct gpu *g, struct gpumem *m, const struct geom *geo,
		   const uint32_t uniforms[FRAME_LAG])
{
	TRY(vkutil_set_layout_create(g, binding_types, GB_B_COUNT, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT,
				     &gb->set_layout));
	TRY(vkutil_pipeline_layout_create(g, gb->set_layout, 0, 0, &gb->layout));
	TRY(vkutil_pool_create(g, binding_types, GB_B_COUNT, FRAME_LAG, &gb->pool));
	TRY(vkutil_sets_allocate(g, gb->pool, gb->set_layout, FRAME_LAG, gb->sets));
	for (uint32_t f = 0; f < FRAME_LAG; f++) {
		const uint32_t res_of[GB_B_COUNT] = {
			[GB_B_FRAME] = uniforms[f],        [GB_B_INSTANCES] = geo->instances[f],
			[GB_B_MATERIALS] = geo->materials[f], [GB_B_POSITIONS] = geo->positions,
			[GB_B_NORMALS] = geo->normals,     [GB_B_INDICES] = geo->indices,
		};
		vkutil_set_write_res(g, m, gb->sets[f], binding_types, GB_B_COUNT, res_of, VK_NULL_HANDLE, NULL);
	}
	return 0;
}

static int
pipeline_create(struct gbuffer *gb, struct gpu *g)
{
	VkShaderModule vs = VK_NULL_HANDLE, fs = VK_NULL_HANDLE;
	int st = vkutil_shader_module(g, "gbuffer_vert", &vs);
	if (st == 0)
		st = vkutil_shader_module(g, "gbuffer_frag", &fs);
	VkPipelineShaderStageCreateInfo stages[2] = {
		{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, NULL, 0, VK_SHADER_STAGE_VERTEX_BIT, vs, "main",
		 NULL},
		{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, NULL, 0, VK_SHADER_STAGE_FRAGMENT_BIT, fs, "main",
		 NULL},
	};
	VkPipelineVertexInputStateCreateInfo vi = {VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
	VkPipelineInputAssemblyStateCreateInfo ia = {VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
	ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
	VkViewport vp = {0.0f, 0.0f, (float)gb->width, (float)gb->height, 0.0f, 1.0f};
	VkRect2D sc = {{0, 0}, {gb->width, gb->height}};
	VkPipelineViewportStateCreateInfo vps = {VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
	vps.viewportCount = 1;
	vps.pViewports = &vp;
	vps.scissorCount = 1;
	vps.pScissors = &sc;
	VkPipelineRasterizationStateCreateInfo rs = {VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
	rs.polygonMode = VK_POLYGON_MODE_FILL;
	rs.cullMode = VK_CULL_MODE_NONE; /* surfaces are two-sided, as in the path tracer */
	rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
	rs.lineWidth = 1.0f;
	VkPipelineMultisampleStateCreateInfo ms = {VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
	ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
	VkPipelineDepthStencilStateCreateInfo ds = {VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
	ds.depthTestEnable = VK_TRUE;
	ds.depthWriteEnable = VK_TRUE;
	ds.depthCompareOp = VK_COMPARE_OP_LESS;
	VkPipelineColorBlendAttachmentState cba[GB_COLOR_COUNT];
	for (uint32_t i = 0; i < GB_COLOR_COUNT; i++)
		cba[i] = (VkPipelineColorBlendAttachmentState){
			.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
					  VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT};
	VkPipelineColorBlendStateCreateInfo cb = {VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
	cb.attachmentCount = GB_COLOR_COUNT;
	cb.pAttachments = cba;
	VkGraphicsPipelineCreateInfo ci = {VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
	ci.stageCount = 2;
	ci.pStages = stages;
	ci.pVertexInputState = &vi;
	ci.pInputAssemblyState = &ia;
	ci.pViewportState = &vps;
	ci.pRasterizationState = &rs;
	ci.pMultisampleState = &ms;
	ci.pDepthStencilState = &ds;
	ci.pColorBlendState = &cb;
	ci.layout = gb->layout;
	ci.renderPass = gb->pass;
	if (st == 0) {
		VkResult r = vkCreateGraphicsPipelines(g->device, VK_NULL_HANDLE, 1, &ci, &g->alloc, &gb->pipeline);
		if (r != VK_SUCCESS)
			st = gpu_fail(r, "vkCreateGraphicsPipelines", __FILE__, __LINE__);
	}
	if (vs)
		vkDestroyShaderModule(g->device, vs, &g->alloc);
	if (fs)
		vkDestroyShaderModule(g->device, fs, &g->alloc);
	return st;
}

int
gbuffer_create(struct gbuffer *gb, struct gpu *g, struct gpumem *m, const struct geom *geo,
	       const uint32_t uniforms[FRAME_LAG])
{
	if (!gb->enabled || gb->traced)
		return 0;
	TRY(render_pass_create(gb, g, m));
	TRY(descriptors_create(gb, g, m, geo, uniforms));
	return pipeline_create(gb, g);
}

void
gbuffer_record(struct gbuffer *gb, VkCommandBuffer cmd, uint32_t slot, const struct scene *s)
{
	if (!gb->enabled || gb->traced)
		return;
	VkClearValue clear[GB_COLOR_COUNT + 1];
	memset(clear, 0, sizeof(clear)); /* depth 0, id 0: background (uint32 0 for the id) */
	clear[GB_COLOR_COUNT].depthStencil.depth = 1.0f;
	VkRenderPassBeginInfo bi = {VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
	bi.renderPass = gb->pass;
	bi.framebuffer = gb->fb;
	bi.renderArea = (VkRect2D){{0, 0}, {gb->width, gb->height}};
	bi.clearValueCount = GB_COLOR_COUNT + 1;
	bi.pClearValues = clear;
	vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
	vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, gb->pipeline);
	vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, gb->layout, 0, 1, &gb->sets[slot], 0, NULL);
	for (uint32_t i = 0; i < s->instance_count; i++) {
		uint32_t tris = s->meshes[s->instances[i].mesh].triangle_count;
		vkCmdDraw(cmd, 3 * tris, 1, 0, i);
	}
	vkCmdEndRenderPass(cmd);
}

void
gbuffer_destroy(struct gbuffer *gb, struct gpu *g)
{
	vkutil_pipeline_destroy(g, &gb->pipeline);
	vkutil_layouts_destroy(g, &gb->pool, &gb->layout, &gb->set_layout);
	if (gb->fb)
		vkDestroyFramebuffer(g->device, gb->fb, &g->alloc);
	if (gb->pass)
		vkDestroyRenderPass(g->device, gb->pass, &g->alloc);
	gb->pass = VK_NULL_HANDLE;
	gb->fb = VK_NULL_HANDLE;
}
