/* pt.h: the path tracing pass: ray tracing pipeline and shader binding
 * table (pt.rgen), or the compute tracer (pt_compute.comp over bvhaccel.h's
 * BVH: a compute pipeline, no binding table); both run pt_shade.glsl.
 *
 * The pipeline is specialized on what the scene calls for (mirrors,
 * emitters, Russian roulette): shaders drop branches the scene cannot reach.
 * Inputs and outputs are bound through the renderer's descriptor set 0
 * (shared.h's B_* bindings); this module owns no images.
 * Lifetime: pt_plan (SBT buffer, before allocation), pt_create, pt_record per frame, pt_destroy.
 */
#ifndef FAUST_PT_H
#define FAUST_PT_H

#include "gpumem.h"

struct pt_variant {
	bool mirrors;
	bool emissive;
	bool russian_roulette;
	bool count_rays;
	bool nee; /* next event estimation (needs emitters and the light buffer) */
	bool gbuffer; /* >>SVGF: raygen writes the G-buffer (gbuffer.h, traced) */
	bool gradients; /* >>temporal gradients: re-shade and keep gradient samples (grad.h) */
	uint32_t tracer; /* enum gpu_tracer: PIPELINE or COMPUTE */
	uint32_t stack; /* compute: entries of each traversal stack (the top level's and the trees' depth bounds) */
	uint32_t world_root; /* compute: the static world tree's root when nothing moves (no top level); else ~0 */
	bool texels; /* compute: loads through texel buffers (pt_compute.comp), else storage buffers (bvhaccel.h) */
};

struct pt {
	struct pt_variant variant;
	VkPipeline pipeline;
	uint32_t sbt;                 /* gpumem id; UINT32_MAX for the compute tracer */
	VkDeviceSize handle_stride;
	VkStridedDeviceAddressRegionKHR rgen, miss, hit, call;
};

/* tracer: enum gpu_tracer, PIPELINE or COMPUTE */
int pt_plan(struct pt *p, struct gpu *g, struct gpumem *m, uint32_t tracer);
int pt_create(struct pt *p, struct gpu *g, struct gpumem *m, VkPipelineLayout layout,
	      const struct pt_variant *v);
/* Traces the tile of w x h pixels at (x, y) (TracePush, shared.h); top_root:
 * the compute tracer's top-level root node (bvhaccel_top_root) */
void pt_record(struct pt *p, struct gpu *g, VkCommandBuffer cmd, VkPipelineLayout layout, VkDescriptorSet set,
	       uint32_t x, uint32_t y, uint32_t w, uint32_t h, uint32_t top_root);
void pt_destroy(struct pt *p, struct gpu *g);

#endif
