/* test_grad.c: --temporal-gradients (A-SVGF, grad.h) on lavapipe, the
 * validation layer on (synchronization validation too: any error fails).
 * The built-in Cornell box, 48x36, 1 spp, 2 bounces, NEE, SVGF with 3
 * a-trous steps, TAA off (the filter's own history is what is measured).
 *
 * - light off: the light (the room's only emitter) goes dark between
 *   frames K - 1 and K. From then on the converged image is black
 *   everywhere, so any energy in the colour history is lag. With gradients
 *   the history's mean luminance at frame K + 3 is below 1% of what it was
 *   at K - 1 (every re-shaded sample lost all of its light: lambda is 1);
 *   plain SVGF (alpha 0.2) still holds over 20% there (0.8^4 = 41% of it
 *   in theory), which shows the check can fail.
 * - static: re-shading an unchanged scene with last frame's random numbers
 *   traces the same path, so the gradient is zero: of the strata that got
 *   a sample (at least half of them) at most 10% differ at all (the mirror
 *   sphere: the camera ray is recomputed to the kept point, rounding
 *   differs), lambda's mean is below 0.02, and after 16 frames the output
 *   matches plain SVGF: mean luminance within 1%, per-pixel RMSE between
 *   the two within 5% of the mean (1/9 of the pixels take last frame's
 *   sample again; everything else is the same arithmetic).
 * - determinism: a moving light, 6 frames, twice: the outputs are
 *   bit-identical (the projection's collisions are settled by atomicMax).
 */
#include "support.h"

#include "dump.h"
#include "err.h"
#include "gpu.h"
#include "mem.h"
#include "pack.h"
#include "renderer.h"
#include "scene.h"

#include <math.h>
#include <string.h>

enum { W = 48, H = 36, N = W * H, K = 6 };

static struct mem M;
static struct gpu G;

static struct render_options
options(bool gradients)
{
	struct render_options o = {.width = W, .height = H, .spp = 1, .bounces = 2, .nee = true, .seed = 3,
				   .taa = TAA_OFF, .svgf_readback = true, .temporal_gradients = gradients};
	test_svgf_set(&o, SVGF_MODE_SVGF, 0.2f, 3);
	return o;
}

static uint32_t
instance_named(const struct scene *s, const char *name)
{
	for (uint32_t i = 0; i < s->instance_count; i++)
		if (strcmp(s->instances[i].name, name) == 0)
			return i;
	return 0;
}

/* the light's material: on (17, 12, 4) until half a frame before frame K, then off */
static void
light_off_at_k(struct scene *s)
{
	struct scene_material *m = &s->materials[s->instances[instance_named(s, "light")].material];
	m->emit_key_count = 2;
	m->emit_times = arena_push(&M.permanent, float, 2);
	m->emit_values = arena_push(&M.permanent, float, 6);
	m->emit_step = arena_push(&M.permanent, uint8_t, 2);
	const float v[6] = {17, 12, 4, 0, 0, 0};
	memcpy(m->emit_values, v, sizeof(v));
	m->emit_times[0] = 0;
	m->emit_times[1] = (float)((K - 0.5) * s->time_step);
	m->emit_step[0] = 0;
	m->emit_step[1] = 1;
}

static double
mean_luminance(const float *rgba, uint32_t n)
{
	double s = 0;
	for (uint32_t i = 0; i < n; i++)
		s += 0.2126 * rgba[i * 4] + 0.7152 * rgba[i * 4 + 1] + 0.0722 * rgba[i * 4 + 2];
	return s / n;
}

/* the colour history's mean luminance after frame K - 1 and after K + 3 */
static void
history_energy(bool gradients, double *before, double *after)
{
	static float hist[N * 4];
	arena_temp t = arena_temp_begin(&M.permanent);
	struct scene s;
	scene_builtin_cornell(&M.permanent, &s);
	light_off_at_k(&s);
	struct render_options o = options(gradients);
	struct renderer r;
	*before = *after = -1;
	CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
	for (uint32_t f = 0; f <= K + 3 && !test_failed_now; f++) {
		CHECK(renderer_frame(&r, f * s.time_step, f ? (f - 1) * s.time_step : 0) == 0, "frame %u", f);
		if (f != K - 1 && f != K + 3)
			continue;
		CHECK(dump_read_image(&r, r.sv.ch[0].hist[0], hist) == 0, "read the history");
		*(f == K - 1 ? before : after) = mean_luminance(hist, N);
	}
	renderer_destroy(&r);
	arena_temp_end(t);
}

TEST(light_off_history_lets_go)
{
	double b_g, a_g, b_p, a_p;
	history_energy(true, &b_g, &a_g);
	history_energy(false, &b_p, &a_p);
	printf("    history mean luminance, frame %d -> %d: gradients %.4g -> %.4g (%.2f%%), plain %.4g -> %.4g (%.1f%%)\n",
	       K - 1, K + 3, b_g, a_g, 100 * a_g / b_g, b_p, a_p, 100 * a_p / b_p);
	CHECK(b_g > 0.01 && b_p > 0.01, "the lit room's history is dark: %g, %g", b_g, b_p);
	CHECK(a_g >= 0 && a_g <= 0.01 * b_g, "with gradients %.4g of %.4g is left by frame K + 3", a_g, b_g);
	CHECK(a_p > 0.2 * b_p, "plain SVGF let go too (%.4g of %.4g): the scene does not test the lag", a_p, b_p);
}

/* Renders the static box for frames frames; out: the linear output.
 * With gradients, also the last frame's raw gradient (gw*gh (new, old)
 * pairs) and lambda's mean. */
static void
render_static(bool gradients, uint32_t frames, float *out, float *raw, uint32_t *strata, double *lambda_mean)
{
	arena_temp t = arena_temp_begin(&M.permanent);
	struct scene s;
	scene_builtin_cornell(&M.permanent, &s);
	struct render_options o = options(gradients);
	struct renderer r;
	CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
	for (uint32_t f = 0; f < frames && !test_failed_now; f++)
		CHECK(renderer_frame(&r, 0, 0) == 0, "frame %u", f);
	const float *hdr, *p;
	CHECK(renderer_read(&r, NULL, &hdr) == 0, "read");
	memcpy(out, hdr, sizeof(float) * N * 4);
	if (gradients) {
		*strata = r.ag.gw * r.ag.gh;
		CHECK(svgf_read(&r.sv, &G, &r.gm, r.cmd_pool, r.ag.raw, &p) == 0, "read the gradient");
		memcpy(raw, p, sizeof(float) * 2 * *strata);
		CHECK(svgf_read(&r.sv, &G, &r.gm, r.cmd_pool, r.ag.alpha, &p) == 0, "read lambda");
		const void *v = p;
		const uint16_t *h = v;
		double sum = 0;
		for (uint32_t i = 0; i < *strata; i++)
			sum += pack_half_to_float(h[i]);
		*lambda_mean = sum / *strata;
	}
	renderer_destroy(&r);
	arena_temp_end(t);
}

TEST(static_scene_gradients_zero)
{
	static float with[N * 4], without[N * 4], raw[N * 2];
	uint32_t strata = 0;
	double lambda = -1;
	render_static(true, 16, with, raw, &strata, &lambda);
	render_static(false, 16, without, NULL, NULL, NULL);
	uint32_t sampled = 0, differ = 0;
	for (uint32_t i = 0; i < strata; i++) {
		float a = raw[2 * i], b = raw[2 * i + 1];
		if (a == 0 && b == 0)
			continue; /* no sample (or a black one: nothing to compare) */
		sampled++;
		differ += fabsf(a - b) > 1e-5f * fmaxf(a, b);
	}
	double mw = mean_luminance(with, N), mp = mean_luminance(without, N), se = 0;
	for (uint32_t i = 0; i < N * 4; i++)
		if (i % 4 != 3)
			se += (with[i] - without[i]) * (with[i] - without[i]);
	double rmse = sqrt(se / (3.0 * N));
	printf("    %u of %u strata sampled, %u differ; lambda mean %.4f; mean luminance %.5f vs %.5f, RMSE between "
	       "%.4f (%.2f%% of the mean)\n",
	       sampled, strata, differ, lambda, mw, mp, rmse, 100 * rmse / mp);
	CHECK(sampled * 2 >= strata, "only %u of %u strata have a gradient sample", sampled, strata);
	CHECK(differ * 10 <= sampled, "%u of %u re-shaded samples differ in a static scene", differ, sampled);
	CHECK(lambda >= 0 && lambda < 0.02, "lambda's mean %.4f in a static scene", lambda);
	CHECK(fabs(mw / mp - 1) < 0.01, "mean luminance %.5f with gradients, %.5f without", mw, mp);
	CHECK(rmse < 0.05 * mp, "RMSE %.4f between the outputs, mean %.4f", rmse, mp);
}

TEST(moving_light_deterministic)
{
	static float a[N * 4], b[N * 4];
	for (int run = 0; run < 2; run++) {
		arena_temp t = arena_temp_begin(&M.permanent);
		struct scene s;
		scene_builtin_cornell(&M.permanent, &s);
		test_path_anim(&M.permanent, &s.instances[instance_named(&s, "light")].anim, 0.6f, 0, 0.3f);
		struct render_options o = options(true);
		struct renderer r;
		CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
		for (uint32_t f = 0; f < 6 && !test_failed_now; f++)
			CHECK(renderer_frame(&r, f * 0.1, f ? (f - 1) * 0.1 : 0) == 0, "frame %u", f);
		const float *hdr;
		CHECK(renderer_read(&r, NULL, &hdr) == 0, "read");
		memcpy(run ? b : a, hdr, sizeof(a));
		renderer_destroy(&r);
		arena_temp_end(t);
	}
	uint32_t diff = 0;
	for (uint32_t i = 0; i < N * 4; i++)
		diff += memcmp(&a[i], &b[i], sizeof(float)) != 0;
	CHECK(diff == 0, "%u of %u values differ between two runs of one seed", diff, N * 4);
}

int
main(void)
{
	if (test_gpu_open(&M, 384, &G) != 0)
		return 1;
	RUN(light_off_history_lets_go);
	RUN(static_scene_gradients_zero);
	RUN(moving_light_deterministic);
	return test_gpu_close(&M, &G, "test_grad");
}
