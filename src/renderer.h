/* renderer.h: the passes of a frame, in order, and their shared resources.
 *
 * A frame: update instance data and the TLAS (only when something moves),
 * trace (pt.c), then resolve (accumulate, tonemap) into the output image; the
 * SVGF passes and TAA slot in between trace and resolve. Init and teardown walk one
 * ordered table forwards and backwards (renderer.c, init_steps[]).
 * Per-frame objects live in [FRAME_LAG] arrays indexed by frame % FRAME_LAG.
 * Does not: present (present_*.c) or parse options (cli.c).
 */
#ifndef FAUST_RENDERER_H
#define FAUST_RENDERER_H

#include "accel.h"
#include "bvhaccel.h"
#include "geom.h"
#include "gpumem.h"
#include "grad.h"
#include "mem.h"
#include "pt.h"
#include "scene.h"
#include "svgf.h"
#include "taa.h"

struct render_options {
	uint32_t width, height;
	uint32_t spp, bounces;
	uint32_t seed;
	float exposure;         /* stops */
	bool accumulate;        /* average frames (static scenes, references) */
	bool trace_whole;       /* never split the trace into tiles (selftest's steady-state count) */
	bool accumulate_naive;  /* plain fp32 sums (drift test only) */
	bool russian_roulette;
	bool force_general;     /* build the general pipeline variant whatever the scene */
	bool count_rays;        /* faust bench: rays traced per frame (last_rays) */
	bool nee;               /* next event estimation with MIS (scenes with emitters) */
	uint32_t tlas_update;   /* enum accel_tlas_update */
	uint32_t tracer;        /* enum gpu_tracer: PIPELINE, COMPUTE, or AUTO = the device's (gpu.tracer) */
	double time_end;        /* the last scene time the run reaches: motion is checked finite up to it */
	VkDeviceSize device_budget; /* bytes, 0 = none; speed trades are planned only within it (gpumem_optional) */
	bool drop_optional;     /* plan without the speed trades (memreport's scaling plan, as the first plan chose) */
	uint32_t display_width, display_height; /* presenting: plan the display-sized copy buffer */
	bool display_device_copy; /* vk-display: that buffer is device-local, a transfer source */
	/* >>SVGF (svgf.h) */
	uint32_t mode;          /* enum svgf_mode: raw, temporal, svgf */
	uint32_t gbuffer;       /* enum gbuffer_source: raster pass, or the path tracer's primary hits */
	uint32_t iterations;    /* a-trous iterations (svgf mode) */
	uint32_t history_tap;   /* colour history after this iteration (0: unfiltered) */
	uint32_t atrous_kernel; /* enum svgf_kernel; AUTO = the device class's (svgf_kernel_auto) */
	uint32_t svgf_geo;      /* tests: enum svgf_geo; AUTO = the device class's (svgf_geo_copy) */
	float color_alpha, moments_alpha; /* temporal EMA weights */
	float sigma_z, sigma_n, sigma_l;  /* a-trous edge-stopping (Schied et al.: 1, 128, 4) */
	float firefly_k;        /* temporal: a sample is clamped to K x its brightest neighbour (0: SV_FIREFLY_K) */
	uint32_t sigma_l_variance; /* enum sigma_l_variance: the luminance scale from both ends of a tap, or the centre */
	bool svgf_test_input;   /* test hook: upload r->sv.test_map instead of tracing */
	bool svgf_readback;     /* --view/--dump: host readback of the SVGF buffers (svgf.h) */
	uint32_t svgf_snap_iteration; /* --view iteration:K: the a-trous iteration kept */
	bool split_lighting;    /* --split-lighting: filter direct and indirect apart (temporal, svgf; raw ignores it) */
	bool temporal_gradients; /* --temporal-gradients: A-SVGF's per-pixel alpha (grad.h; temporal, svgf; raw ignores it) */
	bool no_readback;       /* run, bench: no readback buffers and no linear resolved image (renderer_read fails) */
	/* >>antialiasing (camera.glsl, taa.h) */
	uint32_t pixel_filter;  /* PIXEL_FILTER_* (shared.h); 0 = box */
	uint32_t taa;           /* enum taa_setting; 0 = auto: on in temporal and svgf modes */
	float taa_gamma;        /* TAA's variance clipping: mean +- gamma sigma (0: TAA_GAMMA) */
};

/* GPU timestamps per pass, in frame order */
#define RENDER_TIMER_LIST(X) \
	X(TLAS, "tlas")      \
	X(GBUFFER, "gbuffer") \
	X(GRADPROJ, "gradproj") \
	X(TRACE, "trace")    \
	X(GRADIENT, "gradient") \
	X(TEMPORAL, "temporal") \
	X(VARIANCE, "variance") \
	X(ATROUS, "atrous")  \
	X(REMODULATE, "remodulate") \
	X(TAA, "taa")        \
	X(RESOLVE, "resolve")

enum render_timer {
#define X(id, name) RENDER_TIMER_##id,
	RENDER_TIMER_LIST(X)
#undef X
	RENDER_TIMER_COUNT
};

struct renderer {
	struct gpu *g;
	struct mem *mem;
	const struct scene *scene;
	struct scene_features features;
	struct render_options o;
	struct gpumem gm;
	struct geom geo;
	uint32_t tracer;          /* enum gpu_tracer: PIPELINE (ac) or COMPUTE (bv) */
	struct accel ac;
	struct bvhaccel bv;
	struct pt pt;
	struct gbuffer gb;
	struct grad ag;           /* >>temporal gradients */
	struct svgf sv;
	struct taa taa;

	/* images and buffers (gpumem ids) */
	uint32_t radiance, accum, accum_c, resolved, output;
	uint32_t radiance_ind;    /* --split-lighting's indirect channel; unsplit: radiance (bound, never written) */
	uint32_t resolve_in;      /* what resolve reads: radiance (raw), the remodulated ping (SVGF modes) */
	uint32_t readback_ldr, readback_hdr;
	uint32_t present_copy;    /* display-sized XRGB8888 words; UINT32_MAX when not presenting */
	uint32_t uniforms[FRAME_LAG];
	uint32_t stats[FRAME_LAG];   /* uint[4] per slot, host-visible */

	VkDescriptorSetLayout set_layout;
	VkPipelineLayout layout;
	VkDescriptorPool pool;
	VkDescriptorSet sets[FRAME_LAG];
	VkPipeline resolve_pipeline;
	VkCommandPool cmd_pool;
	VkCommandBuffer cmds[FRAME_LAG];
	VkFence fences[FRAME_LAG];
	VkQueryPool queries;
	bool slot_pending[FRAME_LAG];

	uint32_t init_done;       /* steps of init_steps[] completed */
	uint64_t frame;           /* frames submitted */
	double frame_t;           /* the scene time of the last one (dump: its materials' emission) */
	uint32_t accumulated;     /* frames in the accumulation buffers */
	double last_ms[RENDER_TIMER_COUNT]; /* GPU ms of the last completed frame */
	uint64_t last_rays;       /* rays the last completed frame traced (count_rays) */
	bool timing_ready;        /* last_ms/last_rays hold a completed frame */
	double trace_s_per_px;    /* what a pixel's trace costs (renderer.c, >>split); 0: not measured yet */
	uint64_t tiles_submitted; /* trace tiles submitted on their own (heavy frames) */
};

/* Walks init_steps[]; on a failure undoes every step made so far, the
 * failed one included, and returns its code. Each step passes the test
 * hook err_init_step (FAUST_TEST_FAIL_INIT) once it has made its objects. */
int renderer_create(struct renderer *r, struct gpu *g, struct mem *mem, const struct scene *s,
		    const struct render_options *o);
/* Records and submits frame r->frame at time t; waits for the slot first.
 * Returns FAUST_EXIT_STOPPED, submitting nothing, once a stop was
 * requested (sig.h): every command's frame loop stops there. A heavy
 * frame's trace is split into submissions of about 0.25 s each and a stop
 * is seen between them too (the frame is then dropped). */
int renderer_frame(struct renderer *r, double t, double prev_t);
/* Waits for all frames, copies the output to host memory: rgba8 (w*h*4)
 * and/or linear rgba32f (w*h*4 floats). Either may be NULL. */
int renderer_read(struct renderer *r, const uint8_t **ldr, const float **hdr);
/* The last frame's radiance before accumulation (rgba32f): raw, the path
 * tracer's own output; SVGF modes, the remodulated filter output. Tests
 * and references sum it on the host. */
int renderer_read_radiance(struct renderer *r, const float **hdr);
/* A camera cut to another seed: the next frame starts with no history
 * (SVGF, TAA, accumulation) and draws its samples from seed. */
void renderer_restart(struct renderer *r, uint32_t seed);
/* Bytes of the frame arena a frame pushes (the compute tracer's top level,
 * built on the host when something moves): the host plan's frame part. */
size_t renderer_frame_scratch(const struct renderer *r);
void renderer_destroy(struct renderer *r);
/* memreport: the plan step alone. Declares every resource (buffers and
 * images are created, their requirements queried) and lays them out with
 * gpumem_layout(); no device memory is allocated. r->gm holds the plan until
 * renderer_destroy(). */
int renderer_plan_only(struct renderer *r, struct gpu *g, struct mem *mem, const struct scene *s,
		       const struct render_options *o);
const char *renderer_timer_name(uint32_t i);
/* >>antialiasing (the value names: settings_pixel_filter_names, settings_taa_names) */
/* Does o run the TAA pass? (--taa on, or auto with a jittering filter; not raw) */
bool renderer_taa_enabled(const struct render_options *o);

#endif
