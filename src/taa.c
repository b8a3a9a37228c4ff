/* taa.c: the TAA pass (see taa.h). */
#include "taa.h"

#include "err.h"
#include "geom.h"
#include "scene.h"
#include "shared.h"
#include "vkutil.h"

#include <string.h>

int
taa_plan(struct taa *t, struct gpumem *m, bool enabled, bool linear, uint32_t w, uint32_t h)
{
	memset(t, 0, sizeof(*t));
	t->enabled = enabled;
	t->width = w;
	t->height = h;
	if (!enabled)
		return 0;
	/* rgba16f: the history is a display image (clamped to 65504), not a sum */
	const VkImageUsageFlags use =
		VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
	TRY(gpumem_image(m, "TAA history", GPUMEM_PASS_TAA, VK_FORMAT_R16G16B16A16_SFLOAT, w, h, use, &t->hist));
	gpumem_why(m, t->hist, "antialiased display colour, clamped to 65504, and its length: half");
	gpumem_use(m, t->hist, GPUMEM_AT_TAA, GPUMEM_AT_TAA, true);
	TRY(gpumem_image(m, "TAA history (this frame)", GPUMEM_PASS_TAA, VK_FORMAT_R16G16B16A16_SFLOAT, w, h, use,
			 &t->hist_new));
	/* without a linear result to read back, resolve tonemaps this frame's
	 * history: the antialiased colour, which TAA need not write twice */
	gpumem_why(m, t->hist_new, linear ? "the history's new value until it is copied over it: as the history"
					  : "the history's new value, copied over it; resolve tonemaps it (no readback)");
	gpumem_use(m, t->hist_new, GPUMEM_AT_TAA, GPUMEM_AT_TAA | (linear ? 0 : GPUMEM_AT_RESOLVE | GPUMEM_AT_OUTPUT),
		   false);
	return 0;
}

static const VkDescriptorType binding_types[TAA_B_COUNT] = {
	[TAA_B_FRAME] = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,    [TAA_B_IN] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[TAA_B_GB_DEPTH] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,  [TAA_B_HIST_PREV] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[TAA_B_HIST_CUR] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,  [TAA_B_OUT] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[TAA_B_GB_ID] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,     [TAA_B_INSTANCES] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
};

int
taa_create(struct taa *t, struct gpu *g, struct gpumem *m, const struct gbuffer *gb, const struct geom *geo,
	   uint32_t input, uint32_t output, const uint32_t uniforms[FRAME_LAG])
{
	if (!t->enabled)
		return 0;
	t->output = output;
	/* what can move: under a still camera a pixel of anything else has motion 0 (none derived) */
	const struct scene *s = geo->scene;
	for (uint32_t i = 0; i < s->instance_count; i++)
		if (s->instances[i].anim.kind != SCENE_ANIM_NONE)
			t->animated[i < 63 ? i / 32 : 1] |= 1u << (i < 63 ? i % 32 : 31);
	TRY(vkutil_set_layout_create(g, binding_types, TAA_B_COUNT, VK_SHADER_STAGE_COMPUTE_BIT, &t->set_layout));
	TRY(vkutil_pipeline_layout_create(g, t->set_layout, sizeof(struct TaaPush), VK_SHADER_STAGE_COMPUTE_BIT,
					  &t->layout));
	TRY(vkutil_pool_create(g, binding_types, TAA_B_COUNT, FRAME_LAG, &t->pool));
	TRY(vkutil_sets_allocate(g, t->pool, t->set_layout, FRAME_LAG, t->sets));
	for (uint32_t f = 0; f < FRAME_LAG; f++) {
		const uint32_t res_of[TAA_B_COUNT] = {
			[TAA_B_FRAME] = uniforms[f],  [TAA_B_IN] = input,               [TAA_B_GB_DEPTH] = gb->depth[GB_KEPT],
			[TAA_B_HIST_PREV] = t->hist,  [TAA_B_HIST_CUR] = t->hist_new,   [TAA_B_OUT] = output,
			[TAA_B_GB_ID] = gb->id[GB_KEPT],    [TAA_B_INSTANCES] = geo->instances[f],
		};
		vkutil_set_write_res(g, m, t->sets[f], binding_types, TAA_B_COUNT, res_of, VK_NULL_HANDLE, NULL);
	}
	return vkutil_compute_pipeline(g, "taa_comp", t->layout, NULL, &t->pipeline);
}

void
taa_record(struct taa *t, struct gpumem *m, VkCommandBuffer cmd, uint32_t slot)
{
	if (!t->enabled)
		return;
	struct TaaPush push = {{(t->filtered > 0 ? TAA_FLAG_HISTORY : 0) | (t->output != t->hist_new ? TAA_FLAG_OUT : 0),
				0, t->animated[0], t->animated[1]}};
	float gamma = t->gamma > 0 ? t->gamma : TAA_GAMMA;
	memcpy(&push.flags[1], &gamma, sizeof(float));
	vkutil_dispatch(cmd, t->pipeline, t->layout, t->sets[slot], &push, sizeof(push), t->width, t->height);
	/* the pass has read the old history and written the new one */
	const VkPipelineStageFlags cs = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, tr = VK_PIPELINE_STAGE_TRANSFER_BIT;
	vkutil_barrier(cmd, cs, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT, tr,
		       VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT);
	vkutil_copy_image(cmd, gpumem_get(m, t->hist_new)->image, gpumem_get(m, t->hist)->image, t->width, t->height);
	vkutil_barrier(cmd, tr, VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT, cs | tr,
		       VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT);
	t->filtered++;
}

void
taa_reset(struct taa *t)
{
	t->filtered = 0;
}

void
taa_destroy(struct taa *t, struct gpu *g)
{
	vkutil_pipeline_destroy(g, &t->pipeline);
	vkutil_layouts_destroy(g, &t->pool, &t->layout, &t->set_layout);
}
