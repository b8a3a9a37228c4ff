/* grad.c: temporal gradients (see grad.h). */
#include "grad.h"

#include "err.h"
#include "shared.h"
#include "vkutil.h"

#include <string.h>

/* the grid's images: what each holds, and why in that format */
#define GRAD_WHY_KEY "a 28-bit stratum index and a 4-bit place, compared by atomicMax: r32ui"
#define GRAD_WHY_SRC "instance + 1, triangle and fp32 barycentrics: the same surface point, bit for bit"
#define GRAD_WHY_SEED "a 32-bit RNG state and an fp32 luminance"
#define GRAD_WHY_SUMS "weighted sums of relative changes and of weights over up to 225 strata: fp32"
#define GRAD_WHY_ALPHA "lambda in [0, 1]: half is 1e-3 exact there"

int
grad_plan(struct grad *a, struct gpumem *m, bool enabled, uint32_t w, uint32_t h)
{
	memset(a, 0, sizeof(*a));
	a->enabled = enabled;
	a->gw = enabled ? (w + GRAD_STRATUM - 1) / GRAD_STRATUM : 1;
	a->gh = enabled ? (h + GRAD_STRATUM - 1) / GRAD_STRATUM : 1;
	uint32_t gw = a->gw, gh = a->gh;
	const VkImageUsageFlags st = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
	const VkImageUsageFlags cl = st | VK_IMAGE_USAGE_TRANSFER_DST_BIT; /* cleared each frame */
	TRY(gpumem_image(m, "gradient samples", GPUMEM_PASS_GRADIENT, VK_FORMAT_R32_UINT, gw, gh, cl, &a->samples));
	gpumem_why(m, a->samples, GRAD_WHY_KEY);
	TRY(gpumem_image(m, "gradient", GPUMEM_PASS_GRADIENT, VK_FORMAT_R32G32_SFLOAT, gw, gh, cl, &a->raw));
	gpumem_why(m, a->raw, "a re-shaded and a kept luminance, fireflies included: fp32");
	for (uint32_t k = 0; k < 2; k++) {
		TRY(gpumem_image(m, k ? "gradient pong" : "gradient ping", GPUMEM_PASS_GRADIENT, VK_FORMAT_R32G32_SFLOAT,
				 gw, gh, st, &a->ping[k]));
		gpumem_why(m, a->ping[k], GRAD_WHY_SUMS);
	}
	TRY(gpumem_image(m, "temporal alpha", GPUMEM_PASS_GRADIENT, VK_FORMAT_R16_SFLOAT, gw, gh, st, &a->alpha));
	gpumem_why(m, a->alpha, GRAD_WHY_ALPHA);
	for (uint32_t f = 0; f < FRAME_LAG; f++) {
		char name[GPUMEM_NAME_MAX];
		snprintf(name, sizeof(name), "gradient source [%u]", f);
		TRY(gpumem_image(m, name, GPUMEM_PASS_GRADIENT, VK_FORMAT_R32G32B32A32_UINT, gw, gh, st, &a->src[f]));
		gpumem_why(m, a->src[f], GRAD_WHY_SRC);
		snprintf(name, sizeof(name), "gradient seed [%u]", f);
		TRY(gpumem_image(m, name, GPUMEM_PASS_GRADIENT, VK_FORMAT_R32G32_UINT, gw, gh, st, &a->seed[f]));
		gpumem_why(m, a->seed[f], GRAD_WHY_SEED);
		/* the next frame projects and re-shades them: across frames */
		gpumem_use(m, a->src[f], GPUMEM_AT_TRACE, GPUMEM_AT_GRADPROJ | GPUMEM_AT_TRACE, true);
		gpumem_use(m, a->seed[f], GPUMEM_AT_TRACE, GPUMEM_AT_TRACE, true);
	}
	if (!enabled)
		return 0; /* 1x1 placeholders: bound, never touched; undeclared lifetimes keep their own memory */
	gpumem_use(m, a->samples, GPUMEM_AT_GRADPROJ, GPUMEM_AT_TRACE, false);
	gpumem_use(m, a->raw, GPUMEM_AT_GRADPROJ | GPUMEM_AT_TRACE, GPUMEM_AT_GRADIENT, false);
	for (uint32_t k = 0; k < 2; k++)
		gpumem_use(m, a->ping[k], GPUMEM_AT_GRADIENT, GPUMEM_AT_GRADIENT, false);
	gpumem_use(m, a->alpha, GPUMEM_AT_GRADIENT, GPUMEM_AT_TEMPORAL, false);
	return 0;
}

int
grad_create(struct grad *a, struct gpu *g, VkPipelineLayout layout)
{
	if (!a->enabled)
		return 0;
	TRY(vkutil_compute_pipeline(g, "grad_project_comp", layout, NULL, &a->project));
	return vkutil_compute_pipeline(g, "grad_filter_comp", layout, NULL, &a->filter);
}

static void
clear_image(struct gpumem *m, VkCommandBuffer cmd, uint32_t id)
{
	const VkClearColorValue zero = {{0}};
	const VkImageSubresourceRange range = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
	vkCmdClearColorImage(cmd, gpumem_get(m, id)->image, VK_IMAGE_LAYOUT_GENERAL, &zero, 1, &range);
}

void
grad_record_project(struct grad *a, struct gpumem *m, VkCommandBuffer cmd, VkPipelineLayout layout,
		    VkDescriptorSet set)
{
	if (!a->enabled)
		return;
	const VkPipelineStageFlags sh = m->g->trace_stages; /* the tracer's, and compute */
	const VkAccessFlags rw = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
	/* the last frame's trace and filter are done with them */
	vkutil_barrier(cmd, sh, rw, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
	clear_image(m, cmd, a->samples);
	clear_image(m, cmd, a->raw);
	vkutil_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, sh, rw);
	const struct GradPush p = {{a->frames > 0 ? GRAD_FLAG_HISTORY : 0, 0, 0, 0}};
	if (a->frames > 0)
		vkutil_dispatch(cmd, a->project, layout, set, &p, sizeof(p), a->gw, a->gh);
	a->frames++;
}

void
grad_record_filter(struct grad *a, VkCommandBuffer cmd, VkPipelineLayout layout, VkDescriptorSet set)
{
	if (!a->enabled)
		return;
	for (uint32_t k = 0; k < GRAD_ITERATIONS; k++) {
		if (k > 0)
			vkutil_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
				       VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
				       VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
		const struct GradPush p = {{0, k, 1u << k, k + 1 == GRAD_ITERATIONS}};
		vkutil_dispatch(cmd, a->filter, layout, set, &p, sizeof(p), a->gw, a->gh);
	}
}

void
grad_reset(struct grad *a)
{
	a->frames = 0;
}

void
grad_destroy(struct grad *a, struct gpu *g)
{
	vkutil_pipeline_destroy(g, &a->filter);
	vkutil_pipeline_destroy(g, &a->project);
}
