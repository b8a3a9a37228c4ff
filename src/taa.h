/* taa.h: temporal antialiasing after SVGF's remodulation (shaders/taa.comp).
 *
 * One compute pass: this frame's remodulated radiance (jittered, camera.glsl)
 * blended with the previous frame's antialiased history, reprojected by the
 * motion derived from the G-buffer's depth and id and geo's instance
 * transforms (shaders/gbuffer_motion.glsl; behind a moving instance's edge
 * the mover's, Catmull-Rom where it is fractional, none derived where the
 * camera and the instance are still: taa_create keeps which instances are
 * animated) and clipped to this frame's 3x3 neighbourhood in YCoCg;
 * the result goes into the renderer's antialiased image (rgba32f), which
 * resolve reads; its alpha is how far the clip moved the history (YCoCg
 * distance over the history's luminance, at most 1: --view taa). Where
 * nothing reads a linear result back (faust run, bench) there is no such
 * image: resolve tonemaps this frame's history (rgba16f, clamped to 65504,
 * which the tonemap saturates long before at any exposure above -13 stops).
 * The history is one rgba16f image (rgb colour, a history length), 8 bytes
 * a pixel across frames: the pass reads it at reprojected pixels, so it
 * writes this frame's into a per-frame image (memory the plan shares with
 * what is dead at this step), copied over the history right after.
 * Disabled (raw mode, --taa off): nothing is planned and nothing recorded.
 * Does not: jitter (camera.glsl, the renderer's frame flags) or own its
 * input and output images (svgf.c's, renderer.c's).
 * Lifetime: taa_plan (before gpumem_allocate), taa_create, taa_record per
 * frame, taa_destroy.
 */
#ifndef FAUST_TAA_H
#define FAUST_TAA_H

#include "gbuffer.h"

enum taa_setting { TAA_AUTO, TAA_ON, TAA_OFF }; /* auto: on in temporal and svgf modes */

struct taa {
	bool enabled;
	uint32_t width, height;
	uint32_t hist;               /* gpumem id: the history (across frames) */
	uint32_t hist_new;           /* gpumem id: this frame's, copied over hist */
	uint32_t output;             /* gpumem id: the antialiased image, or hist_new (taa_create) */
	uint64_t filtered;           /* frames: the history is valid from the second */
	float gamma;                 /* variance clipping: mean +- gamma sigma (0: TAA_GAMMA); set after taa_plan */
	uint32_t animated[2];        /* bit i: instance i is animated (bit 63: one from 63 on; taa_create) */
	VkDescriptorSetLayout set_layout;
	VkPipelineLayout layout;
	VkDescriptorPool pool;
	VkDescriptorSet sets[FRAME_LAG];
	VkPipeline pipeline;
};

/* linear: the run reads the linear result back (an antialiased image of its own) */
int taa_plan(struct taa *t, struct gpumem *m, bool enabled, bool linear, uint32_t w, uint32_t h);
/* input: the remodulated image, output: the antialiased image, or
 * t->hist_new where the plan has none (gpumem ids) */
int taa_create(struct taa *t, struct gpu *g, struct gpumem *m, const struct gbuffer *gb, const struct geom *geo,
	       uint32_t input, uint32_t output, const uint32_t uniforms[FRAME_LAG]);
/* Records slot's pass and the history copy; a no-op when disabled. */
void taa_record(struct taa *t, struct gpumem *m, VkCommandBuffer cmd, uint32_t slot);
/* Restarts the history (the next frame has no previous one). */
void taa_reset(struct taa *t);
void taa_destroy(struct taa *t, struct gpu *g);

#endif
