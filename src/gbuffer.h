/* gbuffer.h: the SVGF G-buffer: one raster pass over the path tracer's instances.
 *
 * A VkRenderPass (Vulkan 1.2 core) draws every instance by vertex pulling
 * from geom's buffers with the frame's camera matrices (FrameUniforms), its
 * projection jittered by the frame's sub-pixel offset (camera.glsl), so each
 * pixel's sample meets pt.rgen's primary rays. Per pixel: linear depth (r32f),
 * the world shading normal (octahedral, rg16 snorm), the id: (instance + 1)
 * x 2 + 1 where the back side is seen (r16ui, or r32ui from
 * GB_ID16_INSTANCES instances; albedo and front-side emission are the
 * instance's material's) and the depth's fwidth (gm, r16f; the motion
 * to the previous frame is derived from depth and id where it is read:
 * shaders/gbuffer_motion.glsl); shaders/gbuffer_pack.glsl has the
 * encodings. Depth,
 * normal and id are written into this frame's images (GB_NEW), which live
 * only until the temporal pass (it reads them and the kept ones, the
 * previous frame's surface); right after it they are copied over the
 * kept images (GB_KEPT; svgf_record copies them with the histories),
 * which every later pass and
 * the next frame's temporal pass read: one frame's surface across frames,
 * not two (10 B/px less from the variance pass on). The gradient is read
 * this frame only. With --temporal-gradients and the traced G-buffer the
 * projection reads this frame's images before the tracer writes them, so
 * they (and the gradient) hold the last frame's and live across frames.
 * Traced (--gbuffer trace): no raster pass; pt.rgen writes the same images
 * from the primary hits of its first sample's ray (SC_GBUFFER; the same point),
 * for GPUs whose raster units are few (an H100's) and for lavapipe, where
 * vertex processing of a big mesh costs more than tracing it.
 * Does not: own descriptor bindings in the renderer's set (renderer.c binds
 * the images as B_GB_*). Disabled (raw mode): 1x1 images are planned, so
 * the path tracer's bindings stay valid.
 * Lifetime: gbuffer_plan (before gpumem_allocate), gbuffer_create,
 * gbuffer_record per frame, gbuffer_destroy.
 */
#ifndef FAUST_GBUFFER_H
#define FAUST_GBUFFER_H

#include "geom.h"
#include "gpumem.h"
#include "scene.h"

/* The G-buffer's two surfaces: what the raster pass or the tracer writes
 * this frame, and the copy kept for the passes after the temporal one
 * and, as the previous surface, for the next frame's temporal pass. */
enum gbuffer_surface { GB_NEW, GB_KEPT, GB_SURFACES };

struct gbuffer {
	bool enabled;
	bool traced; /* the path tracer writes it (no raster pass) */
	uint32_t width, height;
	/* gpumem ids: depth, normal, id, this frame's (GB_NEW) and the kept
	 * copy (GB_KEPT); this frame's only: gm (the depth's gradient) */
	uint32_t depth[GB_SURFACES], normal[GB_SURFACES], id[GB_SURFACES], gm;
	uint32_t zbuffer;  /* the raster pass's D32 depth (raster only) */
	VkFormat id_format;
	VkRenderPass pass;
	VkFramebuffer fb;
	VkDescriptorSetLayout set_layout;
	VkPipelineLayout layout;
	VkDescriptorPool pool;
	VkDescriptorSet sets[FRAME_LAG];
	VkPipeline pipeline;
};

enum gbuffer_source { GBUFFER_RASTER, GBUFFER_TRACE };

/* enabled: SVGF modes; traced: enum gbuffer_source is GBUFFER_TRACE;
 * instances: the scene's (the id image's width); projected: temporal
 * gradients project into this frame's images (before a traced G-buffer
 * is written: then they live across frames) */
int gbuffer_plan(struct gbuffer *gb, struct gpumem *m, bool enabled, bool traced, bool projected, uint32_t w,
		 uint32_t h, uint32_t instances);
/* the id's largest 16-bit value is (32766 + 1) x 2 + 1 */
#define GB_ID16_INSTANCES 32768u
/* R16_UINT below GB_ID16_INSTANCES instances, else R32_UINT */
VkFormat gbuffer_id_format(uint32_t instances);
/* uniforms: the renderer's FrameUniforms buffers (gpumem ids) per slot. */
int gbuffer_create(struct gbuffer *gb, struct gpu *g, struct gpumem *m, const struct geom *geo,
		   const uint32_t uniforms[FRAME_LAG]);
/* Draws slot's G-buffer; a no-op when disabled. Its render pass's
 * dependencies make the result visible to ray tracing and compute shaders. */
void gbuffer_record(struct gbuffer *gb, VkCommandBuffer cmd, uint32_t slot, const struct scene *s);
void gbuffer_destroy(struct gbuffer *gb, struct gpu *g);

#endif
