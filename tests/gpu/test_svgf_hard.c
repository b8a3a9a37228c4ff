/* test_svgf_hard.c: SVGF's hard cases on lavapipe, validation on; a missing
 * device fails the binary.
 *
 * Scenes are built here: a 100x100 quad facing the camera at depth 10 (the
 * background, instance 0) and optionally a thin box (2 x 2 x 0.05 units,
 * instance 1) at depth 5 that a keyframed path moves sideways. The camera
 * sits at the origin looking down -z, 60 degrees vertical field of view, so
 * at depth 5 one unit is 12 / (5 tan 30deg) = 4.16 px at 32x24.
 * Inputs come through the renderer's test hook (render_options
 * .svgf_test_input); history lengths are read with the moments (z, dump_read_moments).
 */
#include "dump.h"
#include "err.h"
#include "gpu.h"
#include "image.h"
#include "mem.h"
#include "meshgen.h"
#include "renderer.h"
#include "scene.h"
#include "settings.h"
#include "shared.h"
#include "support.h"
#include "svgf_ref.h"

#include <cglm/cglm.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static struct mem M;
static struct gpu G;

#define W 32
#define H 24
#define N (W * H)

/* bg quad, and a box moving dx units between t = 0 and t = 1 when with_box */
static void
build_scene_at(struct scene *s, bool with_box, float box_dx, float box_z, float box_size)
{
	arena *a = &M.permanent;
	memset(s, 0, sizeof(*s));
	s->time_step = 1.0;
	s->meshes = arena_push(a, struct scene_mesh, 2);
	s->mesh_count = 2;
	meshgen_quad(a, &s->meshes[0]);
	meshgen_box(a, &s->meshes[1]);
	s->materials = arena_push(a, struct scene_material, 1);
	s->material_count = 1;
	for (int c = 0; c < 3; c++)
		s->materials[0].albedo[c] = 0.5f;
	s->instance_count = with_box ? 2 : 1;
	s->instances = arena_push(a, struct scene_instance, 2);
	memset(s->instances, 0, 2 * sizeof(*s->instances));
	mat4 m;
	glm_mat4_identity(m);
	glm_translate(m, (vec3){0, 0, -10});
	glm_rotate(m, GLM_PI_2f, (vec3){1, 0, 0}); /* +y normal to +z: faces the camera */
	glm_scale_uni(m, 100.0f);
	memcpy(s->instances[0].transform, m, sizeof(m));
	glm_mat4_identity(m);
	glm_translate(m, (vec3){-0.5f * box_size * 10.0f / box_z, 0.05f * box_size, -box_z});
	glm_scale(m, (vec3){box_size, box_size, 0.05f});
	memcpy(s->instances[1].transform, m, sizeof(m));
	s->instances[1].mesh = 1;
	test_path_anim(a, &s->instances[1].anim, box_dx, 0, 0);
	s->camera.target[2] = -1;
	s->camera.up[1] = 1;
	s->camera.fov_y_deg = 60;
}

static void
build_scene(struct scene *s, bool with_box, float box_dx)
{
	build_scene_at(s, with_box, box_dx, 5.0f, 2.0f);
}

static struct render_options
opts(uint32_t mode, float alpha, uint32_t iterations)
{
	/* the filter's own checks: fixed inputs at pixel centres, no jitter and
	 * so no TAA after remodulation (test_aa.c tests those) */
	struct render_options o = {.width = W, .height = H, .spp = 1, .bounces = 2, .svgf_test_input = true,
				   .pixel_filter = PIXEL_FILTER_NONE};
	test_svgf_set(&o, mode, alpha, iterations);
	return o;
}

static uint32_t rng_state = 777u;
static double
rnd(void)
{
	rng_state = rng_state * 1664525u + 1013904223u;
	return (double)(rng_state >> 8) / 16777216.0;
}

static double
lum(const float *c)
{
	return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

static void
fill(struct renderer *r, float v)
{
	for (uint32_t i = 0; i < N; i++)
		for (int k = 0; k < 4; k++)
			r->sv.test_map[i * 4 + (uint32_t)k] = k < 3 ? v : 1.0f;
}

/* copies image (gpumem id) of the last frame into out (N * 4 floats) */
static int
grab(struct renderer *r, uint32_t image, float *out)
{
	const float *p;
	TRY(renderer_read(r, NULL, NULL));
	TRY(svgf_read(&r->sv, r->g, &r->gm, r->cmd_pool, image, &p));
	memcpy(out, p, sizeof(float) * 4 * N);
	return 0;
}

/* the last frame's G-buffer in its rgba32f layouts (dump_read_gbuffer) */
static int
grab_gbuffer(struct renderer *r, float *dm, float *ni)
{
	static float scratch[N * 4];
	return dump_read_gbuffer(r, dm ? dm : scratch, ni ? ni : scratch);
}

static uint32_t
last_slot(const struct renderer *r)
{
	return (uint32_t)((r->frame - 1) % FRAME_LAG);
}

static int
frame_out(struct renderer *r, double t, double pt, float *out, float *mom)
{
	TRY(renderer_frame(r, t, pt));
	const float *h;
	TRY(renderer_read(r, NULL, &h));
	if (out)
		memcpy(out, h, sizeof(float) * 4 * N);
	if (mom)
		TRY(dump_read_moments(r, 0, mom));
	return 0;
}

/* One firefly of value v over a flat 0.5 background, SVGF with 5 a-trous
 * iterations, fed in the first frame and again after 4 quiet frames. */
static void
firefly(float v)
{
	struct scene s;
	build_scene(&s, false, 0);
	struct renderer r;
	struct render_options o = opts(SVGF_MODE_SVGF, 0.2f, 5);
	CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
	static float out[N * 4];
	const float bg = 0.5f;
	for (int f = 0; f < 6; f++) {
		fill(&r, bg);
		bool lit = f == 0 || f == 5;
		if (lit)
			for (int k = 0; k < 3; k++)
				r.sv.test_map[(12 * W + 16) * 4 + k] = v;
		CHECK(frame_out(&r, 0, 0, out, NULL) == 0, "frame");
		if (!lit)
			continue;
		uint32_t bright = 0, bad = 0;
		double hi = 0;
		for (uint32_t i = 0; i < N; i++) {
			for (int k = 0; k < 3; k++)
				bad += isfinite(out[i * 4 + (uint32_t)k]) ? 0u : 1u;
			bright += lum(&out[i * 4]) > 10.0 * bg;
			hi = fmax(hi, lum(&out[i * 4]));
		}
		printf("    firefly %g, frame %d: %u pixels over 10x background, brightest %.3g\n", (double)v, f,
		       bright, hi);
		CHECK(bad == 0, "%u non-finite values", bad);
		/* the clamp bounds the firefly at SV_FIREFLY_K x 0.5 = 16: at most its
		 * own pixel can stay over 5; the a-trous taps around it see a
		 * luminance step of 15.5 against phi_l = 4 sigma of a 7x7 window */
		CHECK(bright <= 1, "firefly %g smeared over %u pixels above 10x background", (double)v, bright);
	}
	renderer_destroy(&r);
}

TEST(firefly_1e6)
{
	firefly(1e6f);
}

TEST(firefly_1e5)
{
	firefly(1e5f);
}

/* Static camera: the colour is the EMA with a_n = max(alpha, 1/min(n, cap))
 * and history length min(n, cap), checked against the same recurrence in
 * double for frames 1 .. cap + 8. alpha = 1: exactly the current frame. */
static void
alpha_case(float alpha, uint32_t frames)
{
	struct scene s;
	build_scene(&s, false, 0);
	struct renderer r;
	struct render_options o = opts(SVGF_MODE_TEMPORAL, alpha, 0);
	CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
	static float out[N * 4], mom[N * 4];
	static double ema[N * 3], lmean[N];
	double worst = 0, worst_m = 0;
	uint32_t wrong_n = 0, not_exact = 0;
	const double cap = SV_MAX_HISTORY;
	for (uint32_t f = 0; f < frames; f++) {
		double n = fmin(f + 1.0, cap);
		double a = fmax(alpha, 1.0 / n);
		for (uint32_t i = 0; i < N; i++) {
			float *px = &r.sv.test_map[i * 4];
			for (int k = 0; k < 3; k++) {
				px[k] = (float)(0.2 + rnd());
				double *e = &ema[i * 3 + (uint32_t)k];
				*e = f == 0 ? px[k] : (1 - a) * *e + a * px[k];
			}
			px[3] = 1.0f;
			lmean[i] = f == 0 ? lum(px) : (1 - a) * lmean[i] + a * lum(px);
		}
		CHECK(frame_out(&r, 0, 0, out, mom) == 0, "frame");
		for (uint32_t i = 0; i < N; i++) {
			wrong_n += mom[i * 4 + 2] != (float)n;
			for (int k = 0; k < 3; k++) {
				double e = ema[i * 3 + (uint32_t)k];
				worst = fmax(worst, fabs(out[i * 4 + (uint32_t)k] - e) / e);
				not_exact += out[i * 4 + (uint32_t)k] != r.sv.test_map[i * 4 + (uint32_t)k];
			}
			worst_m = fmax(worst_m, fabs(mom[i * 4] - lmean[i]) / lmean[i]);
		}
	}
	printf("    alpha %g, %u frames: worst colour error %.2g, moment mean %.2g relative\n", (double)alpha, frames,
	       worst, worst_m);
	CHECK(wrong_n == 0, "%u pixel-frames with the wrong history length", wrong_n);
	/* fp32 EMA of <= 40 terms in [0.2, 1.2]: a few 1e-7 relative */
	CHECK(worst < 1e-5, "colour differs from the EMA by %.3g relative", worst);
	CHECK(worst_m < 1e-5, "moment mean differs from the EMA by %.3g relative", worst_m);
	if (alpha == 1.0f)
		CHECK(not_exact == 0, "alpha 1: %u values differ from the current frame", not_exact);
	renderer_destroy(&r);
}

TEST(alpha_one)
{
	alpha_case(1.0f, 4);
}

TEST(alpha_small)
{
	alpha_case(0.01f, (uint32_t)SV_MAX_HISTORY + 8); /* 1/n until the cap, then 1/32 > 0.01 */
	alpha_case(0.1f, 16);                            /* 1/n until n = 10, then 0.1 */
}

/* The camera jumps 50 units sideways (83 px at the background's depth)
 * between two frames: every pixel's history restarts, the output is the
 * current frame. */
TEST(camera_cut)
{
	struct scene s;
	build_scene(&s, false, 0);
	test_path_anim(&M.permanent, &s.camera.anim, 50.0f, 0, 0);
	struct renderer r;
	struct render_options o = opts(SVGF_MODE_TEMPORAL, 0.2f, 0);
	CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
	static float out[N * 4], mom[N * 4];
	fill(&r, 1.0f);
	CHECK(frame_out(&r, 0, 0, NULL, NULL) == 0, "frame 0");
	CHECK(frame_out(&r, 0, 0, NULL, mom) == 0, "frame 1");
	uint32_t two = 0;
	for (uint32_t i = 0; i < N; i++)
		two += mom[i * 4 + 2] == 2.0f;
	CHECK(two == N, "static frames: %u of %u pixels have 2 frames of history", two, N);
	fill(&r, 3.0f);
	CHECK(frame_out(&r, 1, 0, out, mom) == 0, "frame 2");
	uint32_t restarted = 0, exact = 0;
	for (uint32_t i = 0; i < N; i++) {
		restarted += mom[i * 4 + 2] == 1.0f;
		exact += out[i * 4] == 3.0f && out[i * 4 + 1] == 3.0f && out[i * 4 + 2] == 3.0f;
	}
	printf("    camera cut: %u of %u pixels restarted, %u output the current frame\n", restarted, N, exact);
	CHECK(restarted == N, "only %u of %u pixels restarted", restarted, N);
	CHECK(exact == N, "only %u of %u pixels output the current frame", exact, N);
	renderer_destroy(&r);
}

/* Box moving dx units at t 0 -> 1. Pass 1 records the instance ids of the
 * frames; pass 2 (after svgf_reset, same times) feeds each pixel its
 * surface's colour (background 0.25, box 4) and reads history lengths.
 * Expected restarts, from the ids: a pixel now on the background restarts
 * iff no pixel of the 3x3 around it was background before (the temporal
 * pass's 3x3 fallback takes history from any consistent neighbour). */
static void
moving_box(float dx, float z, float size)
{
	struct scene s;
	build_scene_at(&s, true, dx, z, size);
	struct renderer r;
	struct render_options o = opts(SVGF_MODE_TEMPORAL, 0.2f, 0);
	CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
	static float ni[3][N * 4], out[N * 4], mom[N * 4];
	const double t[3] = {0, 0, 1}, pt[3] = {0, 0, 0};
	fill(&r, 0);
	for (int f = 0; f < 3; f++) {
		CHECK(frame_out(&r, t[f], pt[f], NULL, NULL) == 0, "frame");
		CHECK(grab_gbuffer(&r, NULL, ni[f]) == 0, "ni");
	}
	svgf_reset(&r.sv);
	for (int f = 0; f < 3; f++) {
		for (uint32_t i = 0; i < N; i++)
			for (int k = 0; k < 3; k++)
				r.sv.test_map[i * 4 + (uint32_t)k] = ni[f][i * 4 + 3] == 2.0f ? 4.0f : 0.25f;
		CHECK(frame_out(&r, t[f], pt[f], out, mom) == 0, "frame");
	}
	const float *prev = ni[1], *cur = ni[2];
	uint32_t revealed = 0, restarted = 0, expected = 0, mismatch = 0, old_box = 0, new_box = 0,
		 wrong_colour = 0, sky = 0, new_restarted = 0;
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W; x++) {
			uint32_t i = (uint32_t)(y * W + x);
			sky += cur[i * 4 + 3] == 0.0f;
			bool was_box = prev[i * 4 + 3] == 2.0f, is_box = cur[i * 4 + 3] == 2.0f;
			bool rev = was_box && !is_box;
			bool bg_near = false;
			for (int yy = y - 1; yy <= y + 1; yy++)
				for (int xx = x - 1; xx <= x + 1; xx++)
					if (xx >= 0 && yy >= 0 && xx < W && yy < H)
						bg_near = bg_near || prev[(yy * W + xx) * 4 + 3] == 1.0f;
			bool exp_restart = !is_box && !bg_near;
			bool restart = mom[i * 4 + 2] == 1.0f;
			revealed += rev;
			restarted += restart;
			expected += exp_restart;
			mismatch += restart != exp_restart;
			old_box += was_box;
			new_restarted += is_box && restart;
			new_box += is_box;
			if (restart && !rev)
				mismatch++; /* restarted outside the revealed set */
			float want = is_box ? 4.0f : 0.25f;
			wrong_colour += fabsf(out[i * 4] - want) > 1e-6f * want;
		}
	printf("    box at depth %g, dx %g (%.1f px): old footprint %u px, new %u, revealed %u, restarted %u, "
	       "expected %u, new footprint restarted %u\n",
	       (double)z, (double)dx, dx * 12.0 / (z * tan(M_PI / 6)), old_box, new_box, revealed, restarted, expected,
	       new_restarted);
	CHECK(sky == 0, "%u sky pixels", sky);
	CHECK(old_box > 40 && new_box > 40, "box footprints %u, %u px", old_box, new_box);
	CHECK(expected > 0, "nothing expected to restart: the test sees nothing");
	CHECK(mismatch == 0, "%u pixels restart where the ids say otherwise", mismatch);
	/* constant colours per surface: any history from the other surface shows */
	CHECK(wrong_colour == 0, "%u pixels carry another surface's colour", wrong_colour);
	/* the box's new footprint reprojects onto its old one: same instance,
	 * so it keeps its history (the colour check shows it is the box's) */
	CHECK(new_restarted == 0, "%u pixels of the box's new footprint restarted", new_restarted);
	renderer_destroy(&r);
}

/* At depth 5 depth and id both separate box from background; at depth
 * 9.95 (front face 9.925 against 10: inside the temporal pass's 1% depth
 * tolerance, same normal) only the instance id test does. */
TEST(moving_object)
{
	moving_box(1.0f, 5.0f, 2.0f);  /* 4.2 px per frame, box 8.3 px wide */
	moving_box(2.0f, 9.95f, 4.0f); /* 4.2 px per frame, box 8.3 px wide, near the background */
}

TEST(fast_object)
{
	moving_box(3.0f, 5.0f, 2.0f);  /* 12.5 px per frame: more than its width, footprints disjoint */
	moving_box(6.0f, 9.95f, 4.0f); /* the same near the background */
}

/* Flat noiseless input on a plane facing the camera (depth gradient 0,
 * variance 0): the whole SVGF chain returns the input. */
TEST(flat_plane)
{
	struct scene s;
	build_scene(&s, false, 0);
	struct renderer r;
	struct render_options o = opts(SVGF_MODE_SVGF, 0.2f, 5);
	CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
	static float out[N * 4], dm[N * 4];
	double worst = 0;
	uint32_t bad = 0;
	for (int f = 0; f < 5; f++) {
		fill(&r, 0.7f);
		CHECK(frame_out(&r, 0, 0, out, NULL) == 0, "frame");
		for (uint32_t i = 0; i < N; i++)
			for (int k = 0; k < 3; k++) {
				bad += isfinite(out[i * 4 + (uint32_t)k]) ? 0u : 1u;
				worst = fmax(worst, fabs(out[i * 4 + (uint32_t)k] - 0.7) / 0.7);
			}
	}
	CHECK(grab_gbuffer(&r, dm, NULL) == 0, "dm");
	double grad = 0;
	for (uint32_t i = 0; i < N; i++)
		grad = fmax(grad, fabs(dm[i * 4 + 1]));
	printf("    flat plane: max depth gradient %.3g, worst relative change %.3g\n", grad, worst);
	/* fwidth of a constant depth of 10: rounding only, 1 ulp = 9.5e-7 */
	CHECK(grad < 2e-6, "depth gradient %g: not a plane facing the camera", grad);
	CHECK(bad == 0, "%u non-finite values", bad);
	/* renormalised sums of <= 49 taps: a few ulps (ulp(0.7) = 6e-8) */
	CHECK(worst < 1e-5, "output differs from input by %.3g relative", worst);
	/* the history length survives the a-trous iteration that writes the
	 * colour history (it keeps the alpha the variance pass put there) */
	static float mom[N * 4];
	CHECK(dump_read_moments(&r, 0, mom) == 0, "moments");
	uint32_t short_n = 0;
	for (uint32_t i = 0; i < N; i++)
		short_n += mom[i * 4 + 2] != 5.0f;
	CHECK(short_n == 0, "%u pixels without 5 frames of history after 5 frames", short_n);
	renderer_destroy(&r);
}

/* random rgb in [0, 2) with 1 pixel in 50 a 1e3 firefly (exercises the clamp) */
static void
fill_random(struct renderer *r, float *copy)
{
	for (uint32_t i = 0; i < N; i++) {
		bool ff = rnd() < 0.02;
		for (int k = 0; k < 4; k++)
			r->sv.test_map[i * 4 + (uint32_t)k] = k == 3 ? 1.0f : (float)(ff ? 1e3 * rnd() : 2.0 * rnd());
	}
	memcpy(copy, r->sv.test_map, sizeof(float) * 4 * N);
}

/* |gpu - cpu| over max(|cpu|, floor), worst over all pixels and channels */
static double
worst_rel(const float *gpu, const float *cpu, int channels, double floor_)
{
	double worst = 0;
	for (uint32_t i = 0; i < N; i++)
		for (int k = 0; k < channels; k++) {
			double a = gpu[i * 4 + (uint32_t)k], b = cpu[i * 4 + (uint32_t)k];
			double e = fabs(a - b) / fmax(fabs(b), floor_);
			worst = isfinite(a) ? fmax(worst, e) : INFINITY;
		}
	return worst;
}

/* The temporal pass on random input against svgf_ref_temporal, with the
 * box moving 2 units (4.2 px) a frame and the camera 0.15 px (bilinear taps, the
 * 3x3 fallback and disocclusions all occur); moments_alpha equal to the
 * colour's (the moments hold the variance, the mean is the colour
 * history's luminance: svgf_moments.glsl) or not (mean and variance). */
static void
temporal_vs_cpu(float moments_alpha)
{
	struct scene s;
	build_scene_at(&s, true, 8.0f, 9.95f, 4.0f);
	test_path_anim(&M.permanent, &s.camera.anim, 0.3f, 0, 0);
	struct renderer r;
	struct render_options o = opts(SVGF_MODE_TEMPORAL, 0.2f, 0);
	o.moments_alpha = moments_alpha;
	CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
	CHECK(r.sv.mean_lum == (moments_alpha == 0.2f), "moments alpha %g: the mean stored %d", (double)moments_alpha,
	      !r.sv.mean_lum);
	static float in[N * 4], hist[N * 4], momp[N * 4], dmp[N * 4], nip[N * 4], dmc[N * 4], nic[N * 4];
	static float out[N * 4], mom[N * 4], ref_out[N * 4], ref_mom[N * 4];
	double wc = 0, wm = 0;
	uint32_t partial = 0, restarts = 0;
	for (int f = 0; f < 4; f++) {
		double t = f * 0.25, pt = f ? (f - 1) * 0.25 : 0;
		if (f > 0) {
			uint32_t p = last_slot(&r);
			CHECK(grab(&r, r.sv.ch[0].hist[p], hist) == 0 && dump_read_moments(&r, 0, momp) == 0 &&
				      grab_gbuffer(&r, dmp, nip) == 0,
			      "read previous");
		}
		fill_random(&r, in);
		CHECK(renderer_frame(&r, t, pt) == 0, "frame");
		/* the temporal output (written over the radiance), as copied into the colour history */
		CHECK(grab(&r, r.sv.ch[0].hist[0], out) == 0 && dump_read_moments(&r, 0, mom) == 0 &&
			      grab_gbuffer(&r, dmc, nic) == 0,
		      "read");
		struct svgf_ref_gbuf cur = {dmc, nic}, prev = {dmp, nip};
		svgf_ref_temporal(W, H, in, cur, prev, hist, momp, f > 0, 0.2f, moments_alpha, ref_out, ref_mom);
		/* the pass's alpha is the history length (compared with the moments'
		 * z), the variance it used to repeat is the moments' y */
		for (uint32_t i = 0; i < N; i++)
			out[i * 4 + 3] = mom[i * 4 + 1];
		wc = fmax(wc, worst_rel(out, ref_out, 4, 1e-3));
		wm = fmax(wm, worst_rel(mom, ref_mom, 3, 1e-3));
		for (uint32_t i = 0; i < N; i++) {
			partial += fabsf(dmc[i * 4 + 2] - roundf(dmc[i * 4 + 2])) > 0.05f;
			restarts += f > 0 && ref_mom[i * 4 + 2] == 1.0f;
		}
	}
	printf("    temporal vs CPU, moments alpha %g, 4 frames: worst colour/variance %.2g, moments %.2g relative; %u "
	       "pixel-frames with fractional motion, %u disoccluded\n",
	       (double)moments_alpha, wc, wm, partial, restarts);
	CHECK(restarts > 0, "no disocclusion in the sequence");
	CHECK(partial > N, "only %u pixel-frames reproject between pixels", partial);
	/* the same fp32 operations in the same order; the GPU may fuse
	 * multiply-adds: a few ulps, amplified by d^2 in the variance */
	CHECK(wc < 1e-5, "temporal colour/variance differs from the CPU reference by %.3g relative", wc);
	CHECK(wm < 1e-5, "temporal moments differ from the CPU reference by %.3g relative", wm);
	renderer_destroy(&r);
}

TEST(cpu_temporal)
{
	temporal_vs_cpu(0.2f);
	temporal_vs_cpu(0.3f);
}

/* The last a-trous step (iterations k: step 2^(k-1), ping[(k-1)%2] to
 * ping[k%2]) of the kernel under test on random input against
 * svgf_ref_atrous. The Cornell box's G-buffer: walls at 90 degrees, a
 * sphere, box edges. Step 2 reads the geometry from the G-buffer (a GPU's
 * way), steps 1 and 4 from the variance pass's copy (a CPU's). */
TEST(cpu_atrous)
{
	for (uint32_t k = 1; k <= 3; k++) {
		struct scene s;
		scene_builtin_cornell(&M.permanent, &s);
		struct renderer r;
		struct render_options o = opts(SVGF_MODE_SVGF, 0.2f, k);
		o.svgf_geo = k == 2 ? SVGF_GEO_GBUFFER : SVGF_GEO_COPY;
		CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
		CHECK(r.sv.o.kernel == test_kernel, "kernel %u ran, not %u", r.sv.o.kernel, test_kernel);
		CHECK(r.sv.o.geo_copy == (k != 2), "geometry copy %d at step %u", r.sv.o.geo_copy, 1u << (k - 1));
		static float in[N * 4], a[N * 4], b[N * 4], dm[N * 4], ni[N * 4], ref[N * 4];
		double worst = 0;
		for (int f = 0; f < 3; f++) {
			fill_random(&r, in);
			CHECK(renderer_frame(&r, 0, 0) == 0, "frame");
			CHECK(grab(&r, r.sv.ch[0].ping[(k - 1) % 2], a) == 0 && grab(&r, r.sv.ch[0].ping[k % 2], b) == 0 &&
				      grab_gbuffer(&r, dm, ni) == 0,
			      "read");
			struct svgf_ref_gbuf cur = {dm, ni};
			svgf_ref_atrous(W, H, a, cur, 1 << (k - 1), &svgf_kernels[r.sv.o.kernel], ref);
			worst = fmax(worst, worst_rel(b, ref, 4, 1e-2));
		}
		printf("    %s a-trous step %u (geometry from the %s) vs CPU: worst %.2g relative\n",
		       settings_atrous_kernel_names[r.sv.o.kernel], 1u << (k - 1), k == 2 ? "G-buffer" : "copy", worst);
		/* weights through exp (a few ulps on the GPU) and seven squarings
		 * (exact order on both sides); normalised sums of 25 taps: 1e-5 */
		CHECK(worst < 1e-5, "a-trous step %u differs from the CPU reference by %.3g relative", 1u << (k - 1),
		      worst);
		renderer_destroy(&r);
	}
}

/* faust render --view iteration:1 --dump DIR through dump.h: the dumped
 * input is exactly what was fed, index.json lists 11 buffers a frame, and
 * the iteration-1 snapshot of a 3-iteration run equals the final output of
 * a 1-iteration run on the same inputs (history from the temporal pass,
 * history_tap 0, so later iterations do not feed back). */
TEST(dump_and_view)
{
	char dir[] = "/tmp/faust_dump_XXXXXX";
	CHECK(mkdtemp(dir) != NULL, "mkdtemp");
	static float in[2][N * 4], snap[N * 4];
	uint32_t saved = rng_state;
	for (int pass = 0; pass < 2; pass++) {
		struct scene s;
		scene_builtin_cornell(&M.permanent, &s);
		struct render_options o = opts(SVGF_MODE_SVGF, 0.2f, pass == 0 ? 3 : 1);
		o.history_tap = 0;
		struct dump d;
		memset(&d, 0, sizeof(d));
		if (pass == 0)
			CHECK(dump_prepare(&d, "iteration:1", dir, &o) == 0, "dump_prepare");
		struct renderer r;
		CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
		rng_state = saved;
		for (uint32_t f = 0; f < 2; f++) {
			fill_random(&r, in[f]);
			/* test_map is one staging buffer: wait before refilling it */
			CHECK(renderer_frame(&r, 0, 0) == 0 && renderer_read(&r, NULL, NULL) == 0, "frame");
			if (pass == 0)
				CHECK(dump_frame(&d, &r, &M, f) == 0, "dump_frame");
		}
		char path[256];
		snprintf(path, sizeof(path), "%s/view.pfm", dir);
		if (pass == 0) {
			CHECK(dump_write_view(&d, &r, &M, path) == 0, "dump_write_view");
			CHECK(dump_finish(&d) == 0, "dump_finish");
			arena_temp t = arena_temp_begin(&M.permanent);
			float *rgb;
			uint32_t w, h;
			CHECK(image_read_pfm(&M.permanent, path, &rgb, &w, &h) == 0 && w == W && h == H, "view.pfm");
			for (uint32_t i = 0; i < N; i++)
				for (int k = 0; k < 3; k++)
					snap[i * 4 + (uint32_t)k] = rgb[i * 3 + (uint32_t)k];
			snprintf(path, sizeof(path), "%s/f0001_input.pfm", dir);
			CHECK(image_read_pfm(&M.permanent, path, &rgb, &w, &h) == 0 && w == W && h == H, "input.pfm");
			uint32_t diff = 0;
			for (uint32_t i = 0; i < N; i++)
				for (int k = 0; k < 3; k++)
					diff += rgb[i * 3 + (uint32_t)k] != in[1][i * 4 + (uint32_t)k];
			CHECK(diff == 0, "%u dumped input values differ from the fed ones", diff);

			arena_temp_end(t);
		} else {
			const float *fin;
			CHECK(renderer_read(&r, NULL, NULL) == 0 &&
				      svgf_read(&r.sv, &G, &r.gm, r.cmd_pool, r.sv.ch[0].final_ping, &fin) == 0,
			      "read");
			uint32_t diff = 0;
			for (uint32_t i = 0; i < N; i++)
				for (int k = 0; k < 3; k++)
					diff += fin[i * 4 + (uint32_t)k] != snap[i * 4 + (uint32_t)k];
			printf("    iteration 1 of 3 vs a 1-iteration run: %u of %u values differ\n", diff, N * 3);
			CHECK(diff == 0, "the iteration-1 view differs from a 1-iteration run in %u values", diff);
		}
		renderer_destroy(&r);
	}
	char path[256], buf[16384];
	snprintf(path, sizeof(path), "%s/index.json", dir);
	FILE *f = fopen(path, "r");
	size_t len = f ? fread(buf, 1, sizeof(buf) - 1, f) : 0;
	if (f)
		fclose(f);
	buf[len] = 0;
	uint32_t entries = 0;
	for (const char *p = buf; (p = strstr(p, "\"frame\"")) != NULL; p++)
		entries++;
	CHECK(entries == 22, "index.json lists %u entries, expected 2 frames x 11", entries);
	CHECK(buf[0] == '[' && strstr(buf, "\"units\"") != NULL, "index.json is not a list with units");
	char cmd[300];
	snprintf(cmd, sizeof(cmd), "rm -rf '%s'", dir);
	CHECK(system(cmd) == 0, "rm");
}

/* The remodulation in the last a-trous iteration (svgf.fused: the kiosk's
 * and bench's path) against the remodulate pass (readback keeps the
 * filtered image, so the pass runs): the Cornell box traced (albedo and
 * emission through the real G-buffer), 3 frames, no TAA. The same
 * arithmetic in both orders, fp32 stores between: equal to 1e-6. */
/* The fused remodulation against the pass, with the history from
 * iteration 1 and from the temporal output (tap 0: the 3x3 kernels'
 * variance pass then stores only the pixels it filters, svgf.var_direct,
 * and step 1 reads the rest from the history), after 3 frames (every
 * pixel's history under the 4 frames that take it past the variance
 * pass's filter) and after 5 (every pixel's past them). */
TEST(fused_remodulate)
{
	static float out[2][2][N * 4]; /* [fused][after 3 frames, after 5] */
	for (uint32_t tap = 0; tap < 2; tap++) {
		for (int fused = 0; fused < 2; fused++) {
			struct scene s;
			scene_builtin_cornell(&M.permanent, &s);
			struct render_options o = {.width = W, .height = H, .spp = 1, .bounces = 2, .seed = 5, .taa = TAA_OFF,
						   .svgf_readback = !fused, .tracer = test_tracer};
			test_svgf_set(&o, SVGF_MODE_SVGF, 0.2f, 3);
			o.history_tap = 1 - tap;
			struct renderer r;
			CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
			CHECK(r.sv.fused == (fused == 1), "fused %d with readback %d", r.sv.fused, o.svgf_readback);
			bool direct = fused && o.history_tap == 0 && svgf_kernels[r.sv.o.kernel].var_direct;
			CHECK(r.sv.var_direct == direct, "var_direct %d, want %d", r.sv.var_direct, direct);
			for (int f = 0; f < 5; f++) {
				CHECK(renderer_frame(&r, f * s.time_step, (f - 1) * s.time_step) == 0, "frame");
				const float *p;
				if (f == 2 || f == 4) {
					CHECK(renderer_read_radiance(&r, &p) == 0, "read");
					memcpy(out[fused][f / 4], p, sizeof(out[fused][0]));
				}
			}
			renderer_destroy(&r);
		}
		for (int k = 0; k < 2; k++) {
			double worst = worst_rel(out[1][k], out[0][k], 4, 1e-3), mean = 0;
			for (uint32_t i = 0; i < N; i++)
				mean += lum(&out[1][k][i * 4]) / N;
			printf("    history tap %u, %d frames: fused vs separate remodulation: worst %.2g relative (mean "
			       "luminance %.3g)\n",
			       1 - tap, 3 + 2 * k, worst, mean);
			CHECK(mean > 0.01, "the box is dark (%.3g): nothing compared", mean);
			CHECK(worst < 1e-6, "tap %u, %d frames: the fused remodulation differs from the pass by %.3g relative",
			      1 - tap, 3 + 2 * k, worst);
		}
	}
}

int
main(void)
{
	if (test_gpu_open(&M, 384, &G) != 0)
		return 1;
	RUN_KERNELS(firefly_1e6);
	RUN_KERNELS(firefly_1e5);
	RUN(alpha_one);
	RUN(alpha_small);
	RUN(camera_cut);
	RUN(moving_object);
	RUN(fast_object);
	RUN_KERNELS(flat_plane);
	RUN(cpu_temporal);
	RUN_KERNELS(cpu_atrous);
	RUN_KERNELS(dump_and_view);
	RUN_KERNELS(fused_remodulate);
	return test_gpu_close(&M, &G, "test_svgf_hard");
}
