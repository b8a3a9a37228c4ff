/* svgf.h: spatiotemporal variance-guided filtering (Schied et al. 2017).
 *
 * Compute passes after the path tracer, on demodulated illumination
 * (pt.rgen divides by the G-buffer albedo when FRAME_FLAG_DEMODULATE is on):
 *   temporal    reprojection with the G-buffer's motion, 2x2 bilinear then
 *               3x3 consistency-tested history, EMA of colour and of the
 *               luminance mean/variance (EMA Welford, fp32-safe); two
 *               dispatches (the firefly clamp's scales, then the pass,
 *               which writes its output over the radiance), then both
 *               copied over the one colour and one moments history (and
 *               the G-buffer's surface over the kept one: gbuffer.h),
 *               where the variance pass reads them (the moments: the
 *               variance alone where the mean is the colour's luminance,
 *               svgf_mean_from_colour)
 *   variance    7x7 bilateral estimate where history < 4 frames (svgf mode)
 *   a-trous     `iterations` edge-avoiding wavelet steps 1, 2, 4, ...
 *               (svgf mode) of o.kernel's taps (5x5 or 3x3);
 *               iteration `history_tap` feeds the next frame
 *   remodulate  albedo * filtered + emission into the remodulated image,
 *               which resolve tonemaps; where one channel is filtered and
 *               nothing reads it back (s->fused), the last a-trous
 *               iteration does it and writes that image itself
 * Raw mode plans nothing and records only its timestamps.
 * Split lighting (o.split, --split-lighting; Schied et al. 2017 filter
 * direct and indirect apart): two channels, each with its own histories,
 * moments, ping/pong images and descriptor sets; temporal, variance and
 * every a-trous iteration run once per channel (interleaved, one barrier
 * for both), channel 1 reading the renderer's indirect radiance image;
 * remodulate runs once on the sum. The timers cover both channels.
 * Readback (o.readback, faust render --view/--dump): the filter's input is
 * copied to each channel's snap_in before the temporal pass and a-trous
 * iteration o.snap_iteration's output (channel 0) to snap_iter; svgf_read
 * reads any image.
 * Test hook (test_input): the path tracer is replaced by a copy of a host
 * image (svgf.test_map, w*h rgba32f) into the radiance image, and remodulate
 * only copies, so tests feed the filter chosen inputs and read it back.
 * test_map is one buffer for all frames in flight: wait for the frame
 * (renderer_read) before refilling it. Not with o.split (refused).
 * Does not: own the G-buffer (gbuffer.c) or the radiance image (renderer.c).
 * Lifetime: svgf_plan (before gpumem_allocate), svgf_create, svgf_record per
 * frame, svgf_destroy.
 */
#ifndef FAUST_SVGF_H
#define FAUST_SVGF_H

#include "gbuffer.h"

enum svgf_mode {
	SVGF_MODE_RAW = 0,      /* tonemapped path tracer output, as without SVGF */
	SVGF_MODE_TEMPORAL = 1, /* temporal accumulation only */
	SVGF_MODE_SVGF = 2,     /* temporal, variance estimate, a-trous */
};

/* --atrous-kernel: the a-trous step's taps (svgf_kernels[], README's SVGF).
 * AUTO is the device class's (svgf_kernel_auto); ALL only in faust bench,
 * every kernel side by side. */
enum svgf_kernel {
	SVGF_KERNEL_AUTO = 0,
	SVGF_KERNEL_5X5,  /* the paper's 5x5 B3 spline, 25 taps */
	SVGF_KERNEL_3X3,  /* 3x3 linear spline, 9 taps (Q2RTX's A-SVGF) */
	SVGF_KERNEL_3X3_ONCE, /* 3x3, the variance prefilter at step 1 only: 19 image loads for 27 */
	SVGF_KERNEL_ALL,
};
#define SVGF_KERNEL_FIRST SVGF_KERNEL_5X5
#define SVGF_KERNEL_LAST SVGF_KERNEL_3X3_ONCE

/* --iterations auto (the settings row's none word, none_u32): the device
 * class's count (svgf_iterations_auto), from the accuracy sweep at the
 * kiosk's point, and the picture: 5 on every device (2 on a CPU won the
 * RMSE sweep but leaves the showcase blotchy; docs/accuracy.md,
 * A-trous kernels). A history tap or --view iteration:K under auto must
 * name one of the fewest (SVGF_ITERATIONS_FEWEST): it may run on either. */
#define SVGF_ITERATIONS_AUTO UINT32_MAX
#define SVGF_ITERATIONS_CPU 5
#define SVGF_ITERATIONS_GPU 5
#define SVGF_ITERATIONS_FEWEST (SVGF_ITERATIONS_CPU < SVGF_ITERATIONS_GPU ? SVGF_ITERATIONS_CPU : SVGF_ITERATIONS_GPU)

struct svgf_options {
	uint32_t mode;        /* enum svgf_mode */
	uint32_t iterations;  /* a-trous iterations, <= SV_MAX_ITERATIONS */
	uint32_t history_tap; /* 0: unfiltered colour history; k: after iteration k */
	float color_alpha, moments_alpha;
	float sigma_z, sigma_n, sigma_l; /* edge-stopping: depth scale, normal exponent, luminance scale */
	bool test_input;
	bool readback;          /* --view/--dump: host readback and the two snapshot images */
	uint32_t snap_iteration; /* with readback: a-trous iteration (1-based) copied to snap_iter; 0 none */
	bool split;             /* --split-lighting: filter direct and indirect apart (two channels) */
	bool taa;               /* a TAA pass follows: it reads s->remodulated (resolve does otherwise) */
	float firefly_k;        /* temporal: clamp a sample to K x its brightest neighbour (0: SV_FIREFLY_K) */
	bool lum_centre;        /* a-trous: luminance scale from the centre's variance (the paper), not both ends' */
	bool gradients;         /* --temporal-gradients: the temporal pass shortens the history by lambda (grad.h) */
	uint32_t kernel;        /* enum svgf_kernel, FIRST..LAST (resolved: not AUTO) */
	bool geo_copy;          /* the variance pass copies the decoded geometry for the a-trous taps (svgf_geo_copy) */
	bool geo_optional;      /* that copy is a speed trade: left out of a plan over the budget (gpumem_optional) */
};

/* render_options.svgf_geo (tests): where the a-trous taps read the geometry */
enum svgf_geo { SVGF_GEO_AUTO, SVGF_GEO_COPY, SVGF_GEO_GBUFFER };

/* --sigma-l-variance: whose variance scales a tap's luminance difference */
enum sigma_l_variance { SIGMA_L_BOTH, SIGMA_L_CENTRE }; /* names: settings_sigma_l_variance_names */

enum { SVGF_TIMER_TEMPORAL, SVGF_TIMER_VARIANCE, SVGF_TIMER_ATROUS, SVGF_TIMER_REMODULATE, SVGF_TIMER_COUNT };

enum {
	SVGF_STEP_TEMPORAL,
	SVGF_STEP_VARIANCE,
	SVGF_STEP_REMODULATE,
	SVGF_STEP_ATROUS0,
	SVGF_STEP_COUNT = SVGF_STEP_ATROUS0 + 8 /* SV_MAX_ITERATIONS */
};

enum { SVGF_CHANNEL_DIRECT, SVGF_CHANNEL_INDIRECT, SVGF_MAX_CHANNELS };

/* One filtered signal: all of the illumination, or with o.split the direct
 * (channel 0) or the indirect (channel 1) part. */
struct svgf_channel {
	/* gpumem ids; hist: colour, history length; mom: mean, variance (one
	 * image each, twice: the previous and this frame's read the same) */
	uint32_t hist[FRAME_LAG], mom[FRAME_LAG], ping[2];
	uint32_t mom_new;        /* gpumem id: the temporal pass's moments, copied over mom */
	uint32_t snap_in;        /* gpumem id (o.readback): this frame's filter input */
	uint32_t radiance;       /* gpumem id of the renderer's image the channel reads (SV_B_RADIANCE) */
	uint32_t final_ping;     /* image remodulate reads: a ping image, or (temporal mode) the colour history */
	VkDescriptorSet sets[FRAME_LAG][SVGF_STEP_COUNT];
};

struct svgf {
	struct svgf_options o;
	uint32_t width, height;
	uint32_t channels;                                 /* 1, or 2 with o.split */
	bool fused;        /* the last a-trous iteration remodulates (SV_FLAG_FINAL): not split, read back or tested */
	bool var_direct;   /* fused, history tap 0 and a kernel that can: the variance pass stores only what it filters */
	bool mean_lum;     /* the moments hold the variance alone (svgf_mean_from_colour, SV_SC_MEAN_LUM) */
	struct svgf_channel ch[SVGF_MAX_CHANNELS];
	uint32_t remodulated;                              /* gpumem id: remodulate's output (fused: the last ping), resolve's input */
	uint32_t geo;                /* gpumem id (o.geo_copy): the variance pass's geometry copy (SV_B_GEO); else ping[0] stands in */
	uint32_t test_staging, test_readback;              /* gpumem ids, test hook; readback also with o.readback */
	uint32_t snap_iter;          /* gpumem id (o.readback): channel 0 after iteration snap_iteration */
	uint32_t motion;             /* gpumem id: the temporal pass's derived motion (o.readback, test hook; else 1x1) */
	uint32_t grad_alpha;         /* gpumem id: grad.h's lambda (a 1x1 placeholder without o.gradients) */
	struct gpumem *gm;           /* the renderer's, from svgf_create (snapshots) */
	const struct gbuffer *gb;    /* the renderer's, from svgf_create: its surface is kept after the temporal pass */
	float *test_map;         /* test hook: host image uploaded each frame, rgba32f */
	uint64_t filtered;       /* frames filtered: history valid from the second */
	VkDescriptorSetLayout set_layout;
	VkPipelineLayout layout;
	VkDescriptorPool pool;
	VkPipeline temporal, variance, atrous, remodulate;
};

/* What a kernel's shader does (tests/svgf_ref.c mirrors it from here). */
struct svgf_kernel_desc {
	const char *shader;  /* shaders.c's name */
	uint32_t radius;     /* taps: (2 radius + 1)^2 at the step's spacing */
	bool var_once;       /* variance prefilter at step 1 only, the centre's variance after (SV_SC_VAR_ONCE) */
	bool var_direct;     /* its step 1 can read the variance pass's unfiltered pixels where they are (SV_FLAG_VAR_DIRECT) */
};
/* enum svgf_kernel's names: settings_atrous_kernel_names (settings.c, so the
 * board parser links without Vulkan code) */
/* indexed by enum svgf_kernel, FIRST..LAST */
extern const struct svgf_kernel_desc svgf_kernels[];
/* The kernel AUTO stands for on a device of this type (README, Performance). */
uint32_t svgf_kernel_auto(VkPhysicalDeviceType type);
/* The iterations SVGF_ITERATIONS_AUTO stands for on a device of this type. */
uint32_t svgf_iterations_auto(VkPhysicalDeviceType type);
/* enum svgf_geo on a device of this type: AUTO copies on CPUs, where an
 * image load is a call and each tap's two G-buffer loads and decode cost
 * more than the copy's store (README, Performance), where the plan with
 * the copy fits the budget (AUTO makes it optional: svgf_create reads the
 * G-buffer where the layout dropped it); GPUs read the G-buffer. */
bool svgf_geo_copy(uint32_t geo, VkPhysicalDeviceType type);
/* Is the luminance mean's EMA the luminance of the colour history? With
 * equal alphas and an unfiltered colour history (history_tap 0) it is (the
 * same weights, taps and lambda; the EMA is linear), so the moments images
 * hold the variance alone (r32f; svgf_moments.glsl). */
bool svgf_mean_from_colour(const struct svgf_options *o);
int svgf_plan(struct svgf *s, struct gpumem *m, const struct svgf_options *o, uint32_t w, uint32_t h);
/* radiance[c]: the renderer's image channel c reads (gpumem ids);
 * grad_alpha: grad.h's lambda image; remodulate writes the result into
 * s->remodulated, with the albedo and emission of geo's instances'
 * materials. */
int svgf_create(struct svgf *s, struct gpu *g, struct gpumem *m, const struct gbuffer *gb, const struct geom *geo,
		const uint32_t radiance[SVGF_MAX_CHANNELS], uint32_t grad_alpha, const uint32_t uniforms[FRAME_LAG]);
/* Test hook: records the upload of test_map into the radiance image, in
 * place of the path tracer. */
void svgf_record_test_upload(struct svgf *s, struct gpumem *m, VkCommandBuffer cmd, uint32_t radiance);
/* Records slot's passes, each followed by its timestamp query ts[i] in q. */
void svgf_record(struct svgf *s, VkCommandBuffer cmd, uint32_t slot, VkQueryPool q,
		 const uint32_t ts[SVGF_TIMER_COUNT]);
/* Restarts the history (the next frame has no previous one). */
void svgf_reset(struct svgf *s);
/* Copies image (a gpumem id, rgba32f, or rgba16f: then w*h*4 halves) to
 * host memory; needs the test hook or o.readback; the GPU must be idle
 * (after renderer_read). *out: valid until the next call. */
int svgf_read(struct svgf *s, struct gpu *g, struct gpumem *m, VkCommandPool pool, uint32_t image,
	      const float **out);
void svgf_destroy(struct svgf *s, struct gpu *g);

#endif
