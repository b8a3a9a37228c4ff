/* test_grad.c: --temporal-gradients (A-SVGF, grad.h) on lavapipe, the
 * validation layer on (synchronization validation too: any error fails).
 * The built-in Cornell box, 48x36, 1 spp, 2 bounces, NEE, SVGF with 3
 * a-trous steps, TAA off (the filter's own history is what is measured);
 * every test on both tracers (the re-shading is the shared shading code's).
 *
 * One run with gradients and one without of the box whose light (the
 * room's only emitter) goes dark between frames K - 1 and K (K = 12):
 * - light off: from frame K on the converged image is black
 *   everywhere, so any energy in the colour history is lag. With gradients
 *   the history's mean luminance at frame K + 3 is below 1% of what it was
 *   at K - 1 (every re-shaded sample lost all of its light: lambda is 1);
 *   plain SVGF (alpha 0.2) still holds over 20% there (0.8^4 = 41% of it
 *   in theory), which shows the check can fail.
 * - still, frames 0..K-1: re-shading an unchanged scene with last frame's
 *   random numbers traces the same path, so the gradient is zero: of the
 *   strata that got
 *   a sample (at least half of them) at most 10% differ at all (the mirror
 *   sphere: the camera ray is recomputed to the kept point, rounding
 *   differs), lambda's mean is below 0.02, and after K frames the output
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

enum { W = 48, H = 36, N = W * H, K = 12 };

static struct mem M;
static struct gpu G;

static struct render_options
options(bool gradients)
{
	struct render_options o = {.width = W, .height = H, .spp = 1, .bounces = 2, .nee = true, .seed = 3,
				   .taa = TAA_OFF, .svgf_readback = true, .temporal_gradients = gradients,
				   .tracer = test_tracer};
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

/* One run of the box whose light goes off at frame K, with or without
 * gradients: the colour history's mean luminance after frames K - 1 and
 * K + 3; the output after frame K - 1 (the scene still until then); with
 * gradients also that frame's raw gradient (gw*gh (new, old) pairs) and
 * lambda's mean. */
struct run {
	double before, after;
	float out[N * 4];
	float raw[N * 2];
	uint32_t strata;
	double lambda;
};

static void
light_off_run(bool gradients, struct run *u)
{
	static float hist[N * 4];
	arena_temp t = arena_temp_begin(&M.permanent);
	struct scene s;
	scene_builtin_cornell(&M.permanent, &s);
	light_off_at_k(&s);
	struct render_options o = options(gradients);
	struct renderer r;
	u->before = u->after = -1;
	CHECK(renderer_create(&r, &G, &M, &s, &o) == 0, "renderer_create");
	for (uint32_t f = 0; f <= K + 3 && !test_failed_now; f++) {
		CHECK(renderer_frame(&r, f * s.time_step, f ? (f - 1) * s.time_step : 0) == 0, "frame %u", f);
		if (f != K - 1 && f != K + 3)
			continue;
		CHECK(dump_read_image(&r, r.sv.ch[0].hist[0], hist) == 0, "read the history");
		*(f == K - 1 ? &u->before : &u->after) = mean_luminance(hist, N);
		if (f != K - 1)
			continue;
		const float *hdr, *p;
		CHECK(renderer_read(&r, NULL, &hdr) == 0, "read");
		memcpy(u->out, hdr, sizeof(u->out));
		if (!gradients)
			continue;
		u->strata = r.ag.gw * r.ag.gh;
		CHECK(svgf_read(&r.sv, &G, &r.gm, r.cmd_pool, r.ag.raw, &p) == 0, "read the gradient");
		memcpy(u->raw, p, sizeof(float) * 2 * u->strata);
		CHECK(svgf_read(&r.sv, &G, &r.gm, r.cmd_pool, r.ag.alpha, &p) == 0, "read lambda");
		const void *v = p;
		const uint16_t *h = v;
		double sum = 0;
		for (uint32_t i = 0; i < u->strata; i++)
			sum += pack_half_to_float(h[i]);
		u->lambda = sum / u->strata;
	}
	renderer_destroy(&r);
	arena_temp_end(t);
}

TEST(light_off_and_still_scene)
{
	static struct run g, p;
	light_off_run(true, &g);
	light_off_run(false, &p);
	/* frames 0..K-1: a still scene */
	uint32_t sampled = 0, differ = 0;
	for (uint32_t i = 0; i < g.strata; i++) {
		float a = g.raw[2 * i], b = g.raw[2 * i + 1];
		if (a == 0 && b == 0)
			continue; /* no sample (or a black one: nothing to compare) */
		sampled++;
		differ += fabsf(a - b) > 1e-5f * fmaxf(a, b);
	}
	double mw = mean_luminance(g.out, N), mp = mean_luminance(p.out, N), se = 0;
	for (uint32_t i = 0; i < N * 4; i++)
		if (i % 4 != 3)
			se += (g.out[i] - p.out[i]) * (g.out[i] - p.out[i]);
	double rmse = sqrt(se / (3.0 * N));
	printf("    still, frame %d: %u of %u strata sampled, %u differ; lambda mean %.4f; mean luminance %.5f vs %.5f, "
	       "RMSE between %.4f (%.2f%% of the mean)\n",
	       K - 1, sampled, g.strata, differ, g.lambda, mw, mp, rmse, 100 * rmse / mp);
	CHECK(sampled * 2 >= g.strata, "only %u of %u strata have a gradient sample", sampled, g.strata);
	CHECK(differ * 10 <= sampled, "%u of %u re-shaded samples differ in a still scene", differ, sampled);
	CHECK(g.lambda >= 0 && g.lambda < 0.02, "lambda's mean %.4f in a still scene", g.lambda);
	CHECK(fabs(mw / mp - 1) < 0.01, "mean luminance %.5f with gradients, %.5f without", mw, mp);
	CHECK(rmse < 0.05 * mp, "RMSE %.4f between the outputs, mean %.4f", rmse, mp);
	/* the light off from frame K */
	printf("    history mean luminance, frame %d -> %d: gradients %.4g -> %.4g (%.2f%%), plain %.4g -> %.4g (%.1f%%)\n",
	       K - 1, K + 3, g.before, g.after, 100 * g.after / g.before, p.before, p.after, 100 * p.after / p.before);
	CHECK(g.before > 0.01 && p.before > 0.01, "the lit room's history is dark: %g, %g", g.before, p.before);
	CHECK(g.after >= 0 && g.after <= 0.01 * g.before, "with gradients %.4g of %.4g is left by frame K + 3", g.after,
	      g.before);
	CHECK(p.after > 0.2 * p.before, "plain SVGF let go too (%.4g of %.4g): the scene does not test the lag", p.after,
	      p.before);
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
	RUN_TRACERS(light_off_and_still_scene);
	RUN_TRACERS(moving_light_deterministic);
	return test_gpu_close(&M, &G, "test_grad");
}
