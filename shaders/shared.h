/* shared.h: everything that crosses the C/GLSL boundary.
 *
 * Included by C (src/) and by every shader (compiled with -DFAUST_GLSL).
 * Uniform blocks are std140 and storage blocks std430; every member is a
 * vec4, uvec4 or mat4 so both layouts equal the C layout, and the end of
 * this file static-asserts the sizes on the C side. Push constant blocks are
 * structs here too: a shader wraps its struct in its push_constant block,
 * and the C side takes the range's size from sizeof. Each #define says why
 * it has its value.
 */
#ifndef FAUST_SHARED_H
#define FAUST_SHARED_H

#ifdef FAUST_GLSL
#define F_VEC4(n) vec4 n
#define F_UVEC4(n) uvec4 n
#define F_MAT4(n) mat4 n
#define F_STRUCT(n) struct n
#else
#include <stdint.h>
#define F_VEC4(n) float n[4]
#define F_UVEC4(n) uint32_t n[4]
#define F_MAT4(n) float n[16]
#define F_STRUCT(n) struct n
#endif

/* >>tunables */
#define PT_WORKGROUP_X 16     /* compute passes: 16x16 threads (lavapipe: half the per-group cost of 8x8) */
#define PT_WORKGROUP_Y 16
#define PT_DEFAULT_SPP 4      /* the reference renderer's */
#define PT_DEFAULT_BOUNCES 32 /* the reference renderer's */
#define PT_MAX_BOUNCES 256    /* bounds the loop in raygen whatever the user asks */
#define PT_RR_START 3         /* with --russian-roulette: bounces before it starts */
#define PT_RAY_OFFSET 1.9e-6  /* 2^-19: 16 ulps of the largest coordinate (see offset_ray) */
#define PT_MISS_T -1.0        /* payload t of a miss */
#define PT_TRI_EPS 1e-6       /* compute tracer: barycentric slack, so no ray slips between two triangles of a mesh */

/* >>specialization constants (pt.c builds variants from the scene's features) */
#define SC_MIRRORS 0          /* scene has mirrors: keep the specular branch */
#define SC_EMISSIVE 1         /* scene has emitters: keep the emission lookup */
#define SC_RUSSIAN_ROULETTE 2 /* --russian-roulette */
#define SC_COUNT_RAYS 3       /* faust bench: count traced rays (one atomic per pixel) */
#define SC_NEE 4              /* --nee: next event estimation with MIS (scene has emitters) */
#define SC_GBUFFER 5          /* --gbuffer trace: raygen writes the SVGF G-buffer from its primary hits */
#define SC_STACK 6            /* compute tracer: traversal stack entries (the deeper of the top level's bound and the deepest tree) */
#define SC_WORLD_ROOT 7       /* compute tracer: the world tree's root when nothing moves (no top level to walk); else ~0 */
#define SC_GRADIENTS 8        /* --temporal-gradients: re-shade last frame's gradient samples, keep this frame's (grad.h) */

/* >>frame flags (FrameUniforms.size.z) */
#define FRAME_FLAG_ACCUM_RESET 1u   /* accumulation restarts this frame */
#define FRAME_FLAG_ACCUM_NAIVE 2u   /* plain fp32 sums, for the drift test only */
#define FRAME_FLAG_DEMODULATE 4u    /* SVGF: pt writes (radiance - emission) / albedo */
#define FRAME_FLAG_SPLIT 8u         /* --split-lighting (with DEMODULATE): direct to B_RADIANCE, indirect to B_RADIANCE_IND */
#define FRAME_FLAG_JITTER_SAMPLE 16u /* pixel filter, raw: each sample's primary ray through its own random point */
#define FRAME_FLAG_JITTER_FRAME 32u  /* pixel filter, temporal/svgf: one Halton point per frame, G-buffer and rays alike */
#define FRAME_FLAG_GAUSSIAN 64u      /* the points follow the Gaussian filter (else the box) */
#define FRAME_FLAG_STILL_CAMERA 128u /* view_proj and prev_view_proj are the same bits (gbuffer_motion.glsl) */
#define FRAME_FLAG_STILL_INSTANCES 256u /* every instance's to_prev is the identity (gbuffer_motion.glsl) */

/* >>pixel filter (camera.glsl; --pixel-filter) */
#define PIXEL_FILTER_BOX 0u   /* the default (zero in render_options): uniform over the pixel */
#define PIXEL_FILTER_GAUSSIAN 1u
#define PIXEL_FILTER_NONE 2u  /* every ray through the pixel centre, as before the filter */
#define PF_GAUSS_SIGMA 0.5    /* px: pbrt-v4's Gaussian filter (sigma 0.5, radius 1.5) */
#define PF_GAUSS_RADIUS 1.5   /* px: the Gaussian is cut at 3 sigma (a disk: closed-form inverse CDF) */
#define PF_HALTON_PHASES 16u  /* temporal/svgf jitter: Halton(2,3) points 1..16, then again */

/* >>TAA (taa.c, taa.comp) */
#define TAA_B_FRAME 0       /* FrameUniforms */
#define TAA_B_IN 1          /* rgba32f: this frame's remodulated radiance */
#define TAA_B_GB_DEPTH 2    /* r32f G-buffer depth, this frame: with the id, the motion (gbuffer_motion.glsl) */
#define TAA_B_HIST_PREV 3   /* rgba16f: rgb antialiased colour, a history length; previous frame */
#define TAA_B_HIST_CUR 4    /* rgba16f: the same, this frame */
#define TAA_B_OUT 5         /* rgba32f: the renderer's antialiased image, which resolve reads (with TAA_FLAG_OUT; else TAA_B_HIST_CUR's, unwritten) */
#define TAA_B_GB_ID 6       /* r16ui/r32ui G-buffer id, this frame */
#define TAA_B_INSTANCES 7   /* InstanceData[], this frame: the transforms of both frames */
#define TAA_B_COUNT 8
#define TAA_ALPHA 0.1         /* weight of the new frame once the history is full (Karis 2014) */
#define TAA_MAX_HISTORY 16.0  /* alpha = max(TAA_ALPHA, 1/n): a restarted history converges as a plain mean first; n (capped) is what --view taa shows */
#define TAA_GAMMA 2.0         /* variance clipping: the box is mean +- gamma sigma of the 3x3 (Salvi 2016; default of --taa-gamma); 1 darkened noisy input (docs/accuracy.md, Bias) */
#define TAA_FLAG_HISTORY 1u   /* push constant: the previous frame's history is valid */
#define TAA_FLAG_OUT 2u       /* push constant: write TAA_B_OUT (else resolve reads TAA_B_HIST_CUR) */

/* >>material types (scene.h's enum, repeated for GLSL) */
#define MAT_DIFFUSE 0u
#define MAT_MIRROR 1u

/* >>descriptor set 0: the path tracer */
#define B_TLAS 0        /* top-level acceleration structure; compute tracer: this slot's top level as written (unread) */
#define B_FRAME 1       /* FrameUniforms */
#define B_INSTANCES 2   /* InstanceData[], indexed by gl_InstanceCustomIndexEXT */
#define B_MATERIALS 3   /* MaterialData[] */
#define B_POSITIONS 4   /* float[3 * vertices], all meshes */
#define B_NORMALS 5     /* float[3 * vertices] */
#define B_INDICES 6     /* uint[3 * triangles], all meshes, mesh-local indices */
#define B_RADIANCE 7    /* rgba32f: this frame's mean over its samples */
#define B_ACCUM 8       /* rgba32f: running sum of frames (reference, --accumulate) */
#define B_ACCUM_C 9     /* rgba32f: Kahan compensation of B_ACCUM */
#define B_OUTPUT 10     /* rgba8: tonemapped, sRGB-encoded result */
#define B_RESOLVED 11   /* rgba32f: linear result (accumulated mean or this frame) */
#define B_STATS 12      /* uint[4]: x rays traced this frame (with SC_COUNT_RAYS) */
#define B_LIGHTS 13     /* >>NEE: LightHeader then LightTri[] (a one-entry placeholder without --nee) */
#define B_RADIANCE_IND 14 /* rgba32f: --split-lighting's indirect channel (unsplit: B_RADIANCE's image again, unwritten) */
#define B_GB_DEPTH 15   /* r32f: with SC_GBUFFER, raygen writes the G-buffer's linear depth (SV_B_GB_DEPTH) */
#define B_GB_NORMAL 16  /* rg16_snorm: with SC_GBUFFER, the octahedral normal (SV_B_GB_NORMAL) */
#define B_RESOLVE_IN 17 /* what resolve reads: B_RADIANCE's image (raw), the remodulated or antialiased result (rgba32f), or TAA's history of this frame (rgba16f; no readback) */
#define B_GB_ID 18      /* r16ui/r32ui: with SC_GBUFFER, gb_id_pack (SV_B_GB_ID); demodulation reads its material */
#define B_GB_GM 19      /* r16f: with SC_GBUFFER, the depth's screen gradient (SV_B_GB_GM) */
#define B_BVH_NODES 20  /* compute tracer: every tree's BvhNode[], then each slot's top level (pipeline: a placeholder) */
#define B_BVH_TRIS 21   /* compute tracer: BvhTri[] in leaf order (pipeline: a placeholder) */
/* >>temporal gradients (grad.h): images of the stratum grid, ceil(w/3) x ceil(h/3); 1x1 when off */
#define B_GRAD_SAMPLES 22 /* r32ui, this frame: the forward-projected sample of each stratum (grad_key), 0 = none */
#define B_GRAD_SRC 23     /* rgba32ui, this frame: each stratum's chosen sample: instance + 1, triangle, barycentrics' bits */
#define B_GRAD_SRC_PREV 24 /* the same, previous frame: what this frame re-shades */
#define B_GRAD_SEED 25    /* rg32ui, this frame: that sample's RNG seed, its luminance's bits */
#define B_GRAD_SEED_PREV 26 /* the same, previous frame */
#define B_GRAD 27         /* rg32f, this frame: re-shaded luminance, the previous frame's; 0, 0 = no sample */
#define B_GRAD_PING 28    /* rg32f: the a-trous steps on (relative change, weight), ping */
#define B_GRAD_PONG 29    /* the same, pong */
#define B_GRAD_ALPHA 30   /* r16f: the per-pixel temporal alpha lambda in [0, 1] (SV_B_GRAD_ALPHA reads it) */
/* >>compute tracer, texel loads (bvhaccel.h): B_INSTANCES .. B_INDICES again, as uniform texel
 * buffers of the same memory; else (the pipeline, the storage-buffer fallback) those buffers again, unread */
#define B_TX_INSTANCES 31 /* rgba32ui: 13 texels an InstanceData */
#define B_TX_MATERIALS 32 /* rgba32ui: 3 texels a MaterialData */
#define B_TX_POSITIONS 33 /* rgb32f: a vertex */
#define B_TX_NORMALS 34   /* rgb32f: a vertex */
#define B_TX_INDICES 35   /* rgb32ui: a triangle */
/* new bindings go here, then B_COUNT = the last + 1 */
#define B_COUNT 36

/* >>temporal gradients (A-SVGF, Schied et al. 2018; grad.c) */
#define GRAD_STRATUM 3u       /* one gradient sample per 3x3 pixels, as in the paper */
#define GRAD_ITERATIONS 4     /* a-trous steps 1, 2, 4, 8 strata on the gradient: 15 strata (45 px) of radius */
#define GRAD_HISTORY_POW 10.0 /* history length n -> n (1 - lambda)^10 + 1 (Q2RTX's antilag) */
#define GRAD_MIN_LUM 1e-3     /* a sample's change |dL| / max(L, this): paths darker than this count for less */
#define GRAD_LAMBDA_FLOOR 0.05 /* mean relative change left to the history: the showcase's moving scene reaches it nowhere */
#define GRAD_FLAG_HISTORY 1u  /* GradPush: the previous frame's samples are valid */

F_STRUCT(FrameUniforms) {
	F_MAT4(view);
	F_MAT4(proj);
	F_MAT4(view_inv);
	F_MAT4(proj_inv);
	F_MAT4(view_proj);
	F_MAT4(prev_view_proj);
	F_VEC4(camera_pos);  /* xyz; w = time in seconds (mod 2^16, for shaders only) */
	F_UVEC4(frame);      /* x frame index, y seed, z spp, w max bounces */
	F_UVEC4(size);       /* x width, y height, z FRAME_FLAG_*, w frames accumulated before this one */
	F_VEC4(params);      /* x exposure (stops), yzw reserved */
};

F_STRUCT(InstanceData) {
	F_MAT4(model);       /* object to world, this frame */
	F_MAT4(to_prev);     /* this frame's world to the previous frame's: prev model x model^-1, the identity exactly where still (gbuffer_motion.glsl) */
	F_MAT4(normal_model);/* inverse transpose of model (upper 3x3 used) */
	F_UVEC4(info);       /* x material, y first index in B_INDICES, z first vertex, w mesh id */
};

F_STRUCT(MaterialData) {
	F_VEC4(albedo);      /* rgb; w unused */
	F_VEC4(emission);    /* rgb radiance */
	F_UVEC4(info);       /* x MAT_* type */
};

/* >>NEE: the emissive triangles, one CDF over area x emitted luminance.
 * The pmf of triangle i is lum_i * area_i / total; animations are rigid, so
 * the area does not change with time and the density of a light sample in
 * solid angle is lum(Le) / total * d^2 / cos: the same formula at a BSDF hit
 * of an emitter (MIS) needs no per-triangle lookup. */
F_STRUCT(LightHeader) {
	F_UVEC4(count);      /* x emissive triangles */
	F_VEC4(total);       /* x sum of lum * area over them */
};

F_STRUCT(LightTri) {
	F_UVEC4(info);       /* x instance, y first index in B_INDICES (of this triangle), z first vertex, w material */
	F_VEC4(cdf);         /* x CDF up to and including this triangle (0..1], y lum * area / total */
};

/* >>compute tracer: faust's own BVH (bvh.c builds it, pt_compute.comp walks it).
 * An inner node holds both children's boxes; a child is an inner node
 * (count 0: child = its index) or a leaf (bottom level: count triangles
 * from BvhTri child; top level: instance child, count = its mesh's root
 * node + 1). An empty child (a tree of one leaf) has count 0, child 0 and a
 * box at +inf that no ray reaches. uint fields are float bits in C. */
F_STRUCT(BvhNode) {
	F_VEC4(lo_l);        /* xyz left child's box min; w child */
	F_VEC4(hi_l);        /* xyz its max; w count */
	F_VEC4(lo_r);        /* the same for the right child */
	F_VEC4(hi_r);
};

#define BVH_STACK_COUNT_SHIFT 29u /* compute traversal stack entry: child | count << 29 (counts <= 4, children < 2^29: never ~0u, the empty mark) */

F_STRUCT(BvhTri) {
	F_VEC4(v0);          /* xyz first vertex (object space); w mesh-local triangle index */
	F_VEC4(e1);          /* xyz v1 - v0 */
	F_VEC4(e2);          /* xyz v2 - v0 */
};

/* >>SVGF (gbuffer.c, svgf.c): G-buffer raster set and the filter's own set 0 */
#define GB_B_FRAME 0      /* FrameUniforms */
#define GB_B_INSTANCES 1  /* InstanceData[] */
#define GB_B_MATERIALS 2  /* MaterialData[] */
#define GB_B_POSITIONS 3
#define GB_B_NORMALS 4
#define GB_B_INDICES 5
#define GB_B_COUNT 6
#define GB_ALBEDO_MIN 0.001   /* demodulation divides by max(albedo, this) */

#define SV_B_FRAME 0        /* FrameUniforms */
#define SV_B_RADIANCE 1     /* rgba32f: this frame's (demodulated) radiance, the temporal pass's input */
#define SV_B_GB_DEPTH 2     /* r32f G-buffer, this frame: linear depth (0 = sky) */
#define SV_B_GB_NORMAL 3    /* rg16_snorm G-buffer, this frame: octahedral world shading normal */
#define SV_B_GB_DEPTH_PREV 4 /* the same, previous frame */
#define SV_B_GB_NORMAL_PREV 5
#define SV_B_HIST_PREV 6    /* rgba32f colour history, a: history length (frames, fractional): the temporal pass reads the previous frame's */
#define SV_B_HIST_CUR 7     /* the same image: the a-trous iteration history_tap writes this frame's */
#define SV_B_MOM_PREV 8     /* moments: rg32f x mean luminance, y EMA variance; r32f the variance alone (svgf_moments.glsl) (the temporal pass reads the previous frame's) */
#define SV_B_MOM_CUR 9
#define SV_B_IN 10          /* rgba32f rgb colour, a variance (the temporal output's a: history length): the pass's input */
#define SV_B_OUT 11         /* rgba32f: the pass's output */
#define SV_B_INSTANCES 12   /* InstanceData[], this frame: remodulation takes the G-buffer id's material */
#define SV_B_MATERIALS 13   /* MaterialData[], this frame (albedo, emission: gbuffer_pack.glsl) */
#define SV_B_IN2 15         /* rgba32f: remodulate with SV_FLAG_SPLIT: the indirect channel's filtered result */
#define SV_B_GB_ID 16       /* r16ui/r32ui G-buffer, this frame: (instance + 1) x 2 + back side (0 = sky; gbuffer_pack.glsl) */
#define SV_B_GB_ID_PREV 17  /* the same, previous frame */
#define SV_B_GB_GM 14       /* r16f G-buffer, this frame only: fwidth(depth) (the motion: gbuffer_motion.glsl) */
#define SV_B_GRAD_ALPHA 18  /* r16f, stratum grid: --temporal-gradients' lambda (grad.h); 1x1 when off */
#define SV_B_MOTION 19      /* rg32f: the temporal pass's derived motion (px), with SV_FLAG_WRITE_MOTION (readback); 1x1 otherwise */
#define SV_B_GEO 20         /* rgba32f, with SV_SC_GEO_COPY (CPUs): the variance pass's copy of load_geo (xyz normal, w depth) for the a-trous taps */
#define SV_B_COUNT 21
#define SV_MAX_HISTORY 32.0   /* history length cap: alpha never falls below 1/32 */
#define SV_SPATIAL_HISTORY 4.0 /* below this many frames, variance is estimated spatially (7x7) */
#define SV_SIGMA_N 128.0      /* normal edge-stopping exponent (Schied et al. 2017); normal_weight() squares 7 times */
#define SV_SIGMA_L 4.0        /* luminance edge-stopping scale (default of --sigma-l) */
#define SV_SIGMA_Z 1.0        /* depth edge-stopping scale (default of --sigma-z) */
#define SV_FIREFLY_K 32.0     /* temporal: a sample is clamped to this times its brightest neighbour (default of --firefly-clamp) */
#define SV_MAX_ITERATIONS 8   /* a-trous iterations: steps 1..128 */
#define SV_SC_SIGMA_N_PAPER 0 /* specialization constant: sigma_n is SV_SIGMA_N (seven squarings, no pow) */
#define SV_SC_VAR_ONCE 1      /* specialization constant, svgf_atrous_3x3: variance prefilter at step 1 only (3x3-once) */
#define SV_SC_GEO_COPY 2      /* specialization constant: the a-trous taps read SV_B_GEO, one load, not the G-buffer's two and a decode (svgf_geo.glsl) */
#define SV_SC_MEAN_LUM 3      /* specialization constant: the moments images hold the variance alone, the mean is the colour history's luminance (svgf_moments.glsl) */
/* push constants of the SVGF passes */
#define SV_FLAG_HISTORY 1u    /* previous frame's history is valid */
#define SV_FLAG_WRITE_HIST 2u /* a-trous: this iteration also writes the colour history (keeping its alpha); variance: store the history length there first */
#define SV_FLAG_REMODULATE 4u /* remodulate pass: albedo * c + emission of the id's material (off: copy, test hook) */
#define SV_FLAG_SPLIT 8u      /* remodulate pass: c is SV_B_IN + SV_B_IN2 (direct + indirect, --split-lighting) */
#define SV_FLAG_GRADIENTS 16u /* temporal pass: shorten the history by lambda (SV_B_GRAD_ALPHA) */
#define SV_FLAG_FIREFLY 256u /* temporal pass, first dispatch: the firefly clamp's scale into the radiance's alpha */
#define SV_FLAG_WRITE_MOTION 64u /* temporal pass: store the motion in SV_B_MOTION (dump, tests) */
#define SV_FLAG_LUM_CENTRE 32u /* a-trous: the luminance scale from the centre's variance alone (the paper; --sigma-l-variance centre) */
#define SV_FLAG_FINAL 128u    /* a-trous: the last iteration writes the remodulated colour (svgf_remod.glsl) into SV_B_OUT, the remodulate pass's output */
#define SV_FLAG_VAR_DIRECT 512u /* variance: store only what it filters; a-trous step 1 (3x3 shader): read the rest from the history and moments (svgf.var_direct) */


/* >>push constants (one struct a pass; the shader's block holds it as `pc`) */
F_STRUCT(ResolvePush) {
	F_UVEC4(mode);       /* x 1 = accumulate (--accumulate), y 1 = write the linear result (readback), zw 0 */
};

/* the tracer's, after ResolvePush (offset 16): a heavy frame is traced in
 * tiles, one GPU submission each (renderer.c, >>split) */
F_STRUCT(TracePush) {
	F_UVEC4(tile);       /* xy the tile's first pixel, zw its size */
	F_UVEC4(top);        /* compute tracer: x this slot's top-level root in B_BVH_NODES, yzw 0 */
};

F_STRUCT(SvgfPush) {
	F_VEC4(p);           /* x colour alpha, y moments alpha, z sigma_z, w sigma_l */
	F_UVEC4(q);          /* x SV_FLAG_*, y a-trous step, z sigma_n's float bits, w the firefly clamp's K (float bits) */
};

/* >>temporal gradients: the projection and filter passes (renderer's layout, bytes 0-15) */
F_STRUCT(GradPush) {
	F_UVEC4(q);          /* x GRAD_FLAG_*, y a-trous iteration, z its step in strata, w 1 on the last */
};

F_STRUCT(TaaPush) {
	F_UVEC4(flags);      /* x TAA_FLAG_*, y the clip's gamma (float bits), zw bit i: instance i animated (w's bit 31: one from 63 on) */
};

F_STRUCT(PresentPush) {
	F_UVEC4(sizes);      /* src w, src h, dst w, dst h */
	F_UVEC4(rect);       /* x0, y0, w, h of the image on the display */
	F_UVEC4(stride);     /* x row stride in words, y swap red and blue, z OR mask, w 0 */
};

#ifndef FAUST_GLSL
#define SHARED_FRAME_UNIFORMS_SIZE 448
#define SHARED_INSTANCE_DATA_SIZE 208
#define SHARED_MATERIAL_DATA_SIZE 48
#define SHARED_LIGHT_HEADER_SIZE 32
#define SHARED_LIGHT_TRI_SIZE 32
#define SHARED_BVH_NODE_SIZE 64
#define SHARED_BVH_TRI_SIZE 48
#define SHARED_RESOLVE_PUSH_SIZE 16
#define SHARED_SVGF_PUSH_SIZE 32
#define SHARED_TRACE_PUSH_SIZE 32
#define SHARED_PRESENT_PUSH_SIZE 48
#define SHARED_TAA_PUSH_SIZE 16
#define SHARED_GRAD_PUSH_SIZE 16
/* the GLSL layouts (std140/std430, all vec4s) are these sizes: a C struct that differs has padding or a typo */
_Static_assert(sizeof(struct FrameUniforms) == SHARED_FRAME_UNIFORMS_SIZE, "FrameUniforms layout");
_Static_assert(sizeof(struct InstanceData) == SHARED_INSTANCE_DATA_SIZE, "InstanceData layout");
_Static_assert(sizeof(struct MaterialData) == SHARED_MATERIAL_DATA_SIZE, "MaterialData layout");
_Static_assert(sizeof(struct LightHeader) == SHARED_LIGHT_HEADER_SIZE, "LightHeader layout");
_Static_assert(sizeof(struct LightTri) == SHARED_LIGHT_TRI_SIZE, "LightTri layout");
_Static_assert(sizeof(struct BvhNode) == SHARED_BVH_NODE_SIZE, "BvhNode layout");
_Static_assert(sizeof(struct BvhTri) == SHARED_BVH_TRI_SIZE, "BvhTri layout");
_Static_assert(sizeof(struct ResolvePush) == SHARED_RESOLVE_PUSH_SIZE, "ResolvePush layout");
_Static_assert(sizeof(struct SvgfPush) == SHARED_SVGF_PUSH_SIZE, "SvgfPush layout");
_Static_assert(sizeof(struct TracePush) == SHARED_TRACE_PUSH_SIZE, "TracePush layout");
_Static_assert(sizeof(struct PresentPush) == SHARED_PRESENT_PUSH_SIZE, "PresentPush layout");
_Static_assert(sizeof(struct TaaPush) == SHARED_TAA_PUSH_SIZE, "TaaPush layout");
_Static_assert(sizeof(struct GradPush) == SHARED_GRAD_PUSH_SIZE && SHARED_GRAD_PUSH_SIZE <= SHARED_RESOLVE_PUSH_SIZE,
	       "GradPush layout: within the renderer layout's compute range before TracePush");
/* Vulkan guarantees maxPushConstantsSize >= 128 */
_Static_assert(SHARED_PRESENT_PUSH_SIZE <= 128 && SHARED_SVGF_PUSH_SIZE <= 128, "push constants fit everywhere");
#endif

#endif
