/* grad.h: temporal gradients (A-SVGF, Schied et al. 2018), so that SVGF's
 * history lets go where the shading changed (a light switched off, moved).
 *
 * Per frame, on a grid of 3x3-pixel strata (GRAD_STRATUM):
 *   keep       the tracer keeps, at one pixel a stratum (drawn each frame,
 *              grad_source_pixel), its first sample's surface (instance,
 *              triangle, barycentrics), RNG seed and luminance (src, seed)
 *   project    the next frame moves each kept surface with its instance,
 *              projects it and, where the G-buffer sees it, names it in the
 *              stratum it lands in (samples; grad_project.comp)
 *   re-shade   the tracer's first sample at that pixel starts from the kept
 *              surface with the kept seed: the same path under this frame's
 *              lights and geometry; (new, old) luminance into raw
 *   filter     GRAD_ITERATIONS a-trous steps over each sample's relative
 *              change |new - old| / max(new, old) (weight 1 a sample) and
 *              lambda = their mean less GRAD_LAMBDA_FLOOR, rescaled, into
 *              alpha (grad_filter.comp)
 * svgf_temporal.comp then shortens the history to n (1 - lambda)^10 + 1 and
 * moves the blend weights of colour and moments lambda of the way to 1
 * (Quake II RTX's antilag), so where lambda is 1 the frame starts over. The re-shaded sample is one of
 * the pixel's samples (no extra path); with the traced G-buffer that pixel
 * also traces its own primary ray for it.
 * The passes run on the renderer's pipeline layout and set 0 (shared.h's
 * B_GRAD_*), like resolve; with gradients off every image is 1x1 and no
 * pass is recorded.
 * Does not: trace (pt_shade.glsl does the keeping and re-shading) or own
 * the history (svgf.c).
 * Lifetime: grad_plan (before gpumem_allocate), grad_create,
 * grad_record_project and grad_record_filter per frame (grad_reset at a
 * camera cut), grad_destroy.
 */
#ifndef FAUST_GRAD_H
#define FAUST_GRAD_H

#include "geom.h"
#include "gpumem.h"

struct grad {
	bool enabled;
	uint32_t gw, gh;                 /* the stratum grid (1x1 when off) */
	uint32_t samples, raw, alpha;    /* gpumem ids, this frame's */
	uint32_t ping[2];
	uint32_t src[FRAME_LAG], seed[FRAME_LAG]; /* kept samples, per frame slot (live across frames) */
	VkPipeline project, filter;
	uint64_t frames;                 /* frames since the last reset: re-shading from the second */
};

/* enabled: --temporal-gradients in a mode that filters (w x h pixels). */
int grad_plan(struct grad *a, struct gpumem *m, bool enabled, uint32_t w, uint32_t h);
/* layout: the renderer's (set 0 = shared.h's B_*, GradPush in its compute range). */
int grad_create(struct grad *a, struct gpu *g, VkPipelineLayout layout);
/* Before the trace: clears this frame's samples and raw gradient and
 * projects the last frame's kept samples (set: this slot's). */
void grad_record_project(struct grad *a, struct gpumem *m, VkCommandBuffer cmd, VkPipelineLayout layout,
			 VkDescriptorSet set);
/* After the trace, before the temporal pass: the a-trous steps and lambda. */
void grad_record_filter(struct grad *a, VkCommandBuffer cmd, VkPipelineLayout layout, VkDescriptorSet set);
/* A camera cut: the next frame has no kept samples to re-shade. */
void grad_reset(struct grad *a);
void grad_destroy(struct grad *a, struct gpu *g);

#endif
