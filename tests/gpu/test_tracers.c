/* test_tracers.c: the compute tracer against the ray tracing pipeline, on
 * lavapipe with the validation layer on.
 *
 * - Converged images agree: the Cornell box and the showcase, rendered by
 *   each tracer with its own seed (independent estimates), per-pixel means
 *   over F frames within 4 standard errors of each other (the standard
 *   error from the spread of the F per-frame means); with Gaussian errors
 *   6e-5 of the values lie beyond 4 SE, so at most 0.1% may.
 * - The traced G-buffer: the same instance at each pixel (but on edges,
 *   where two traversals may round a ray onto either triangle) and the same
 *   depth, with the camera and two instances moving.
 * - The compute tracer's storage-buffer loads (for devices whose
 *   maxTexelBufferElements the scene does not fit; FAUST_MAX_TEXELS forces
 *   them here) give the texel loads' image and G-buffer bit for bit: the
 *   same values, loaded another way (moving camera and instances, so the
 *   top level and instance transforms; NEE, so the lights' loads and a
 *   lit image at 1 spp; the traced G-buffer).
 * - A device created for the compute tracer has no ray tracing extension
 *   enabled and renders (closed sphere: the furnace's exact answer).
 */
#include "support.h"

#include "dump.h"
#include "err.h"
#include "gpu.h"
#include "mem.h"
#include "renderer.h"
#include "scene.h"

#include <stdlib.h>
#include <string.h>

static struct mem M;
static struct gpu G;

/* Per-pixel mean and standard error over frames frames of s with o (each
 * frame at time 0): mean[i], se[i] for every rgba value. */
static int
frame_stats(const struct scene *s, const struct render_options *o, uint32_t frames, double *mean, double *se)
{
	uint32_t n = o->width * o->height * 4;
	struct renderer r;
	int st = renderer_create(&r, &G, &M, s, o);
	memset(mean, 0, sizeof(double) * n);
	memset(se, 0, sizeof(double) * n);
	for (uint32_t f = 0; f < frames && st == 0; f++) {
		const float *h;
		st = renderer_frame(&r, 0, 0);
		if (st == 0)
			st = renderer_read_radiance(&r, &h);
		for (uint32_t i = 0; st == 0 && i < n; i++) {
			mean[i] += h[i];
			se[i] += (double)h[i] * h[i];
		}
	}
	for (uint32_t i = 0; i < n; i++) {
		mean[i] /= frames;
		double var = (se[i] / frames - mean[i] * mean[i]) * frames / (frames - 1.0);
		se[i] = sqrt(fmax(var, 0.0) / frames);
	}
	if (st == 0 || r.init_done)
		renderer_destroy(&r);
	return st;
}

/* The instance id + 1 each pixel centre's primary ray hits (0: none), from
 * tracer's traced G-buffer. */
static int
primary_ids(const struct scene *s, uint32_t w, uint32_t h, uint32_t tracer, float *ni)
{
	struct render_options o = {.width = w, .height = h, .spp = 1, .bounces = 0, .mode = SVGF_MODE_TEMPORAL,
				   .color_alpha = 0.2f, .moments_alpha = 0.2f, .gbuffer = GBUFFER_TRACE,
				   .svgf_readback = true, .tracer = tracer};
	struct renderer r;
	int st = renderer_create(&r, &G, &M, s, &o);
	if (st == 0)
		st = renderer_frame(&r, 0, 0);
	if (st == 0)
		st = renderer_read(&r, NULL, NULL);
	float *dm = malloc(sizeof(float) * 4 * w * h);
	if (st == 0)
		st = dump_read_gbuffer(&r, dm, ni);
	free(dm);
	if (st == 0 || r.init_done)
		renderer_destroy(&r);
	return st;
}

/* Does pixel p or a neighbour see another instance, in either tracer? The
 * primary ray goes through the pixel centre in every sample: where it runs
 * along an edge of two surfaces (a wall's corner) the two traversals may
 * put it on either side, or on a quad's overhang past the wall, and that
 * pixel has no mean to converge to. */
static bool
on_edge(float *const ids[2], uint32_t w, uint32_t h, uint32_t p)
{
	int x = (int)(p % w), y = (int)(p / w);
	float id = ids[0][p * 4 + 3];
	for (int t = 0; t < 2; t++)
		for (int dy = -1; dy <= 1; dy++)
			for (int dx = -1; dx <= 1; dx++) {
				int xx = x + dx, yy = y + dy;
				if (xx < 0 || yy < 0 || xx >= (int)w || yy >= (int)h)
					continue;
				if (ids[t][((uint32_t)yy * w + (uint32_t)xx) * 4 + 3] != id)
					return true;
			}
	return false;
}

/* Both tracers on s: the share of rgb values more than 4 SE apart, over
 * the pixels off the edges (on_edge). */
static void
converged_agree(const struct scene *s, uint32_t w, uint32_t h, uint32_t spp, uint32_t frames, const char *what)
{
	uint32_t n = w * h * 4;
	double *mean[2], *se[2];
	float *ids[2];
	for (int t = 0; t < 2; t++) {
		ids[t] = malloc(sizeof(float) * n);
		CHECK(primary_ids(s, w, h, t ? GPU_TRACER_COMPUTE : GPU_TRACER_PIPELINE, ids[t]) == 0, "%s: G-buffer", what);
	}
	for (int t = 0; t < 2; t++) {
		mean[t] = malloc(sizeof(double) * n);
		se[t] = malloc(sizeof(double) * n);
		struct render_options o = {.width = w, .height = h, .spp = spp, .bounces = 6, .nee = true,
					   .seed = 11u + (uint32_t)t,
					   .tracer = t ? GPU_TRACER_COMPUTE : GPU_TRACER_PIPELINE};
		CHECK(frame_stats(s, &o, frames, mean[t], se[t]) == 0, "%s: rendering with tracer %d", what, t);
	}
	uint32_t beyond = 0, values = 0, edges = 0;
	double sum[2] = {0, 0}, worst = 0;
	for (uint32_t i = 0; i < n; i++) {
		if (i % 4 == 3)
			continue;
		if (on_edge(ids, w, h, i / 4)) {
			edges++;
			continue;
		}
		double d = fabs(mean[0][i] - mean[1][i]), sig = sqrt(se[0][i] * se[0][i] + se[1][i] * se[1][i]);
		beyond += d > 4 * sig + 1e-6 * fmax(mean[0][i], 1e-3); /* + fp32 rounding where both are exact */
		worst = fmax(worst, d / (sig + 1e-30));
		values++;
		sum[0] += mean[0][i];
		sum[1] += mean[1][i];
	}
	printf("    %s: %u of %u values beyond 4 SE (worst %.1f SE); %u pixels on edges left out; image means %.5f (pipeline), "
	       "%.5f (compute)\n",
	       what, beyond, values, worst, edges / 3, sum[0] / values, sum[1] / values);
	CHECK(sum[0] > 0.01 * values, "%s: the image is black", what);
	CHECK(values / 3 >= w * h / 2, "%s: only %u of %u pixels off the edges", what, values / 3, w * h);
	CHECK(beyond * 1000 <= values, "%s: %u of %u per-pixel means differ by more than 4 SE", what, beyond, values);
	for (int t = 0; t < 2; t++) {
		free(mean[t]);
		free(se[t]);
		free(ids[t]);
	}
}

TEST(cornell_converges_to_the_same_image)
{
	arena_temp t = arena_temp_begin(&M.permanent);
	struct scene s;
	scene_builtin_cornell(&M.permanent, &s);
	converged_agree(&s, 32, 24, 8, 24, "cornell");
	arena_temp_end(t);
}

TEST(showcase_converges_to_the_same_image)
{
	arena_temp t = arena_temp_begin(&M.permanent);
	struct scene s;
	int st = scene_open(&M.permanent, "scenes/showcase.scene", &s);
	if (st != 0) {
		arena_temp_end(t);
		CHECK(st == 0, "scenes/showcase.scene does not load (make test fetches its meshes: tools/fetch-assets)");
		return;
	}
	converged_agree(&s, 32, 24, 8, 16, "showcase");
	arena_temp_end(t);
}

/* The Cornell box with the camera and two instances moving. */
static void
moving_cornell(struct scene *s)
{
	scene_builtin_cornell(&M.permanent, s);
	test_path_anim(&M.permanent, &s->camera.anim, 1, 0, 0);
	s->instances[7].anim = (struct scene_anim){.kind = SCENE_ANIM_SPIN, .axis = {0, 1, 0}, .speed = 3.0f};
	s->instances[6].anim = (struct scene_anim){.kind = SCENE_ANIM_ORBIT, .axis = {0, 1, 0},
						   .center = {0, 0.33f, 0}, .speed = 2.0f};
}

/* The traced G-buffer of each tracer, camera and two instances moving:
 * ids and linear depth at each pixel centre. */
TEST(traced_gbuffer_ids_and_depths_agree)
{
	enum { GW = 48, GH = 36, N = GW * GH };
	static float img[2][2][N * 4]; /* tracer, image (dm, ni) */
	for (uint32_t t = 0; t < 2; t++) {
		arena_temp tmp = arena_temp_begin(&M.permanent);
		struct scene s;
		moving_cornell(&s);
		struct render_options o = {.width = GW, .height = GH, .spp = 1, .bounces = 1,
					   .mode = SVGF_MODE_TEMPORAL, .color_alpha = 0.2f, .moments_alpha = 0.2f,
					   .gbuffer = GBUFFER_TRACE, .svgf_readback = true,
					   .tracer = t ? GPU_TRACER_COMPUTE : GPU_TRACER_PIPELINE};
		struct renderer r;
		CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
		CHECK(renderer_frame(&r, 0.0, 0.0) == 0, "frame 0");
		CHECK(renderer_frame(&r, 0.05, 0.0) == 0, "frame 1");
		CHECK(renderer_read(&r, NULL, NULL) == 0, "read");
		CHECK(dump_read_gbuffer(&r, img[t][0], img[t][1]) == 0, "read the G-buffer");
		renderer_destroy(&r);
		arena_temp_end(tmp);
	}
	uint32_t differ = 0, surface = 0;
	double worst_z = 0;
	for (uint32_t i = 0; i < N; i++) {
		float id = img[0][1][i * 4 + 3];
		if (id != img[1][1][i * 4 + 3]) {
			differ++;
			continue;
		}
		if (id == 0)
			continue;
		surface++;
		worst_z = fmax(worst_z, fabs(img[0][0][i * 4] - img[1][0][i * 4]) / img[0][0][i * 4]);
	}
	printf("    %u surface pixels; instance differs at %u; worst depth %.2g relative\n", surface, differ, worst_z);
	CHECK(surface > N / 2, "only %u surface pixels", surface);
	CHECK(differ <= N / 200, "instance differs at %u of %u pixels (edges only: at most 0.5%%)", differ, N);
	/* both interpolate the hit triangle's world vertices: barycentrics
	 * from two intersection tests differ by a few ulps */
	CHECK(worst_z < 1e-5, "depth differs by %.2g relative", worst_z);
}

/* The compute tracer with texel loads (loads 0) and with storage-buffer
 * loads (1, FAUST_MAX_TEXELS=16): radiance, then the G-buffer's two images. */
TEST(storage_loads_match_texel_loads)
{
	enum { SW = 32, SH = 24, SN = SW * SH * 4 };
	static float img[2][3][SN];
	for (uint32_t k = 0; k < 2; k++) {
		arena_temp tmp = arena_temp_begin(&M.permanent);
		struct scene s;
		moving_cornell(&s);
		struct render_options o = {.width = SW, .height = SH, .spp = 1, .bounces = 2, .nee = true,
					   .mode = SVGF_MODE_TEMPORAL, .color_alpha = 0.2f, .moments_alpha = 0.2f,
					   .gbuffer = GBUFFER_TRACE, .svgf_readback = true, .tracer = GPU_TRACER_COMPUTE};
		if (k)
			setenv("FAUST_MAX_TEXELS", "16", 1);
		struct renderer r;
		int st = renderer_create(&r, &G, &M, &s, &o);
		unsetenv("FAUST_MAX_TEXELS");
		CHECK(st == 0, "renderer_create");
		CHECK(r.bv.texels == !k, "loads %u: texels %d", k, r.bv.texels);
		const float *h;
		CHECK(renderer_frame(&r, 0.0, 0.0) == 0 && renderer_frame(&r, 0.05, 0.0) == 0, "frames");
		CHECK(renderer_read_radiance(&r, &h) == 0, "read the radiance");
		memcpy(img[k][0], h, sizeof(img[k][0]));
		CHECK(renderer_read(&r, NULL, NULL) == 0 && dump_read_gbuffer(&r, img[k][1], img[k][2]) == 0,
		      "read the G-buffer");
		renderer_destroy(&r);
		arena_temp_end(tmp);
	}
	uint32_t differ = 0, lit = 0;
	for (uint32_t i = 0; i < SN; i++) {
		lit += img[0][0][i] > 0;
		for (uint32_t j = 0; j < 3; j++)
			differ += memcmp(&img[0][j][i], &img[1][j][i], sizeof(float)) != 0;
	}
	printf("    %u values lit; %u of %u differ between the loads\n", lit, differ, 3 * SN);
	CHECK(lit > SN / 4, "only %u of %u radiance values lit", lit, SN);
	CHECK(differ == 0, "%u of %u values differ between texel and storage-buffer loads", differ, 3 * SN);
}

/* Last: a device of its own, created for the compute tracer. */
TEST(compute_tracer_needs_no_ray_tracing)
{
	uint32_t errors = G.validation_errors;
	CHECK(gpu_destroy(&G) == 0 && errors == 0, "validation errors with both tracers: %u", errors);
	mem_finish(&M);
	CHECK(mem_init(&M, 256) == 0, "mem_init");
	struct gpu_options go = {.validate = true, .tracer = GPU_TRACER_COMPUTE};
	CHECK(gpu_create(&G, &M.driver, &go) == 0, "gpu_create for the compute tracer");
	CHECK(!G.has_rt && G.tracer == GPU_TRACER_COMPUTE, "has_rt %d, tracer %u", G.has_rt, G.tracer);
	for (uint32_t i = 0; i < G.enabled_ext_count; i++)
		CHECK(strstr(G.enabled_exts[i], "ray_tracing") == NULL &&
			      strstr(G.enabled_exts[i], "acceleration_structure") == NULL &&
			      strstr(G.enabled_exts[i], "deferred_host_operations") == NULL,
		      "%s enabled", G.enabled_exts[i]);
	arena_temp t = arena_temp_begin(&M.permanent);
	struct scene s;
	scene_builtin_closed_sphere(&M.permanent, &s, 0.5f, 1.0f);
	float *hdr = malloc(sizeof(float) * 16 * 16 * 4);
	struct render_options o = {.width = 16, .height = 16, .spp = 1, .bounces = 3};
	struct renderer r;
	int st = renderer_create(&r, &G, &M, &s, &o);
	if (st == 0)
		st = renderer_frame(&r, 0, 0);
	const float *h;
	if (st == 0)
		st = renderer_read(&r, NULL, &h);
	CHECK(st == 0, "rendering on a device without ray tracing");
	/* the furnace: every path meets the sphere, Le (1 + rho + rho^2 + rho^3) exactly */
	double worst = 0;
	for (uint32_t i = 0; st == 0 && i < 16 * 16 * 4; i++)
		if (i % 4 != 3)
			worst = fmax(worst, fabs(h[i] - 1.875) / 1.875);
	CHECK(worst < 1e-5, "furnace off by %.2g relative", worst);
	if (st == 0 || r.init_done)
		renderer_destroy(&r);
	free(hdr);
	arena_temp_end(t);
	/* main's test_gpu_close ends this device */
}

int
main(void)
{
	if (test_gpu_open(&M, 512, &G) != 0)
		return 1;
	RUN(cornell_converges_to_the_same_image);
	RUN(showcase_converges_to_the_same_image);
	RUN(traced_gbuffer_ids_and_depths_agree);
	RUN(storage_loads_match_texel_loads);
	RUN(compute_tracer_needs_no_ray_tracing);
	return test_gpu_close(&M, &G, "test_tracers");
}
