/* test_aa.c: antialiasing on lavapipe, validation on: the pixel filter
 * (camera.glsl), the per-frame jitter and the TAA pass (taa.comp).
 *
 * - edge coverage: an emitting quadrant (x > ex, y > ey in pixels, at a
 *   known sub-pixel offset) on a black background, bounces 0, so a sample is
 *   Le or 0 and a converged pixel is Le times the filter's weight over the
 *   quadrant: box, the covered area; Gaussian, the integral of the cut
 *   Gaussian (computed here to 1e-6); none, 0 or Le at the pixel centre.
 *   65,536 spp: the standard error of a pixel is at most 0.5 / 256 = 0.002 Le,
 *   so the 1% tolerance is 5 standard errors.
 * - determinism: the same seed gives the same bytes (raw with the box
 *   filter, svgf with jitter and TAA); another seed does not.
 * - convergence: the Cornell box under svgf + TAA (1 spp, NEE) approaches
 *   the accumulated box-filtered image: RMSE after 32 frames below that
 *   after 4, 20% below svgf without TAA, and under a bound (14 in 8-bit
 *   units; measured 11.6).
 * - no ghost: an emitting block moving 2 px a frame over an emitting wall
 *   (bounces 0: no noise, so every residual is the pipeline's): after 16
 *   frames, the wall behind it is the wall to 1% of the contrast, and the
 *   block is the block.
 * - a slow edge: the same block moving 0.1 px a frame (the showcase's light
 *   moves 0.05-0.1): after 40 frames the edge behind it sits where the
 *   converged image has it and is as sharp, the edge ahead lags at most
 *   0.35 px (bounds at the test).
 */
#include "support.h"

#include "err.h"
#include "renderer.h"
#include "scene.h"
#include "shared.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static struct mem M;
static struct gpu G;
static bool have_gpu;

#define FOV 40.0
#define EW 16 /* the edge image */
#define EH 12
#define EX 7.3 /* the quadrant's corner, in pixels (x right, y down) */
#define EY 5.6

static int
parse(const char *text, struct scene *s)
{
	return scene_parse(&M.permanent, "test_aa", NULL, (const uint8_t *)text, strlen(text), s);
}

/* The quadrant x > EX, y > EY of the image plane at depth 1: a quad of
 * side 4 whose corner is there, facing the camera at the origin. */
static int
quadrant_scene(struct scene *s)
{
	double t = tan(FOV * M_PI / 360.0), aspect = (double)EW / EH;
	double x0 = (EX / EW * 2.0 - 1.0) * t * aspect, y0 = -(EY / EH * 2.0 - 1.0) * t;
	char text[512];
	snprintf(text, sizeof(text),
		 "camera position 0 0 0 target 0 0 -1 fov %g\n"
		 "material lit diffuse 0 0 0 emission 1 1 1\n"
		 "mesh q quad\n"
		 "instance e q lit translate %.9g %.9g -1 rotate 90 1 0 0 scale 4\n",
		 FOV, x0 + 2.0, y0 - 2.0);
	return parse(text, s);
}

/* int over x in (dx, R) of exp(-x^2/2s^2) * int over y in (dy, sqrt(R^2 - x^2)) of exp(-y^2/2s^2) */
static double
gauss_quadrant(double dx, double dy)
{
	const double s = PF_GAUSS_SIGMA, R = PF_GAUSS_RADIUS, k = s * M_SQRT2;
	double a = fmax(dx, -R), sum = 0;
	const int n = 20000;
	if (a >= R)
		return 0;
	double h = (R - a) / n;
	for (int i = 0; i < n; i++) {
		double x = a + (i + 0.5) * h, top = sqrt(R * R - x * x), lo = fmax(dy, -top);
		if (lo < top)
			sum += exp(-x * x / (2 * s * s)) * (erf(top / k) - erf(lo / k)) * h;
	}
	return sum;
}

/* the filter's weight of the quadrant for pixel (i, j) */
static double
coverage(uint32_t filter, uint32_t i, uint32_t j)
{
	double cx = i + 0.5, cy = j + 0.5;
	if (filter == PIXEL_FILTER_NONE)
		return cx > EX && cy > EY ? 1.0 : 0.0;
	if (filter == PIXEL_FILTER_BOX)
		return fmin(fmax(i + 1.0 - EX, 0.0), 1.0) * fmin(fmax(j + 1.0 - EY, 0.0), 1.0);
	/* the offset must land in the quadrant: offset > EX - cx */
	return gauss_quadrant(EX - cx, EY - cy) / gauss_quadrant(-2 * PF_GAUSS_RADIUS, -2 * PF_GAUSS_RADIUS);
}

static int
render_scene(const struct scene *s, const struct render_options *o, uint32_t frames, float *hdr)
{
	arena_temp t = arena_temp_begin(&M.permanent);
	struct renderer r;
	int st = renderer_create(&r, &G, &M, s, o);
	for (uint32_t f = 0; st == 0 && f < frames; f++)
		st = renderer_frame(&r, f * s->time_step, f ? (f - 1) * s->time_step : 0);
	const float *h;
	if (st == 0)
		st = renderer_read(&r, NULL, &h);
	if (st == 0)
		memcpy(hdr, h, sizeof(float) * 4 * o->width * o->height);
	if (st == 0 || r.init_done)
		renderer_destroy(&r);
	arena_temp_end(t);
	return st;
}

static void
edge_coverage(uint32_t filter, uint32_t frames, uint32_t spp, double tol)
{
	static float img[EW * EH * 4];
	arena_temp t = arena_temp_begin(&M.permanent);
	struct scene s;
	CHECK(quadrant_scene(&s) == 0, "scene");
	struct render_options o = {.width = EW, .height = EH, .spp = spp, .bounces = 0, .accumulate = true,
				   .pixel_filter = filter, .seed = 3};
	int st = render_scene(&s, &o, frames, img);
	arena_temp_end(t);
	CHECK(st == 0, "render: %d", st);
	if (st != 0)
		return;
	double worst = 0;
	uint32_t partial = 0, wi = 0, wj = 0;
	for (uint32_t j = 0; j < EH; j++)
		for (uint32_t i = 0; i < EW; i++) {
			double want = coverage(filter, i, j);
			partial += want > 1e-3 && want < 1 - 1e-3;
			for (uint32_t c = 0; c < 3; c++) {
				double e = fabs(img[(j * EW + i) * 4 + c] - want);
				if (e > worst) {
					worst = e;
					wi = i;
					wj = j;
				}
			}
		}
	printf("    %u partly covered pixels; worst |pixel - coverage x Le| = %.2g Le at (%u, %u) (coverage %.4f)\n",
	       partial, worst, wi, wj, coverage(filter, wi, wj));
	CHECK(filter == PIXEL_FILTER_NONE ? partial == 0 : partial >= EW / 2, "%u partly covered pixels", partial);
	CHECK(worst <= tol, "pixel (%u, %u) is %.4g off its coverage %.4f", wi, wj, worst, coverage(filter, wi, wj));
}

/* A converged image of scene s at time t (4 accumulated frames of ro) into
 * out: the truth a moving edge is measured against. */
static int
render_truth(const struct scene *s, const struct render_options *ro, double t, float *out, size_t bytes)
{
	arena_temp t2 = arena_temp_begin(&M.permanent);
	struct renderer r;
	int st = renderer_create(&r, &G, &M, s, ro);
	for (uint32_t f = 0; st == 0 && f < 4; f++)
		st = renderer_frame(&r, t, t);
	const float *h;
	if (st == 0)
		st = renderer_read(&r, NULL, &h);
	if (st == 0)
		memcpy(out, h, bytes);
	if (st == 0 || r.init_done)
		renderer_destroy(&r);
	arena_temp_end(t2);
	return st;
}

TEST(edge_coverage_box)
{
	if (!have_gpu)
		SKIP("no Vulkan device");
	edge_coverage(PIXEL_FILTER_BOX, 4, 16384, 0.01);
}

TEST(edge_coverage_gaussian)
{
	if (!have_gpu)
		SKIP("no Vulkan device");
	edge_coverage(PIXEL_FILTER_GAUSSIAN, 4, 16384, 0.01);
}

/* pixel centres: no sample ever crosses the edge, so exact */
TEST(edge_coverage_none)
{
	if (!have_gpu)
		SKIP("no Vulkan device");
	edge_coverage(PIXEL_FILTER_NONE, 1, 16, 1e-6);
}

enum { CW = 64, CH = 48 };

TEST(same_seed_same_bytes)
{
	if (!have_gpu)
		SKIP("no Vulkan device");
	static uint8_t a[CW * CH * 4], b[CW * CH * 4];
	static float ha[CW * CH * 4], hb[CW * CH * 4];
	struct render_options raw = {.width = CW, .height = CH, .spp = 2, .bounces = 4, .seed = 11};
	struct render_options sv = raw;
	test_svgf_set(&sv, SVGF_MODE_SVGF, 0.2f, 5); /* jitter and TAA: the defaults */
	const struct render_options *cfg[] = {&raw, &sv};
	const uint32_t frames[] = {2, 5};
	for (uint32_t k = 0; k < 2; k++) {
		struct render_options o = *cfg[k];
		CHECK(test_render_cornell(&M, &G, &o, frames[k], a, ha) == 0, "render %u", k);
		CHECK(test_render_cornell(&M, &G, &o, frames[k], b, hb) == 0, "render %u again", k);
		CHECK(memcmp(a, b, sizeof(a)) == 0 && memcmp(ha, hb, sizeof(ha)) == 0, "%s: the same seed differs",
		      k ? "svgf" : "raw");
		o.seed++;
		CHECK(test_render_cornell(&M, &G, &o, frames[k], b, hb) == 0, "render %u, seed + 1", k);
		CHECK(memcmp(ha, hb, sizeof(ha)) != 0, "%s: another seed gives the same image", k ? "svgf" : "raw");
	}
}

/* Static Cornell box, 1 spp, 4 bounces, NEE: svgf + TAA against a 256-spp
 * box-filtered accumulation (tonemapped, 8-bit units). */
TEST(svgf_taa_converges)
{
	if (!have_gpu)
		SKIP("no Vulkan device");
	static uint8_t ref[CW * CH * 4], img[CW * CH * 4];
	struct render_options o = {.width = CW, .height = CH, .spp = 64, .bounces = 4, .nee = true,
				   .accumulate = true, .seed = 5};
	CHECK(test_render_cornell(&M, &G, &o, 4, ref, NULL) == 0, "reference");
	o = (struct render_options){.width = CW, .height = CH, .spp = 1, .bounces = 4, .nee = true, .seed = 1};
	test_svgf_set(&o, SVGF_MODE_SVGF, 0.2f, 5);
	double e[3];
	const uint32_t frames[3] = {4, 32, 32};
	for (uint32_t k = 0; k < 3; k++) {
		o.taa = k < 2 ? TAA_ON : TAA_OFF;
		CHECK(test_render_cornell(&M, &G, &o, frames[k], img, NULL) == 0, "svgf %u", k);
		e[k] = test_rmse_rgba8(img, ref, CW * CH);
	}
	printf("    RMSE vs 256 spp (8-bit units): svgf+TAA after 4 frames %.4f, after 32 %.4f; svgf alone after 32 %.4f\n", e[0],
	       e[1], e[2]);
	CHECK(e[1] < e[0], "TAA did not converge: RMSE %.4f after 32 frames, %.4f after 4", e[1], e[0]);
	/* measured 11.6 against 18.5 (lavapipe; the 256-spp reference's own
	 * noise is part of both): TAA must keep at least a fifth of that gain */
	CHECK(e[1] < 0.8 * e[2], "TAA %.4f is not 20%% below svgf alone %.4f", e[1], e[2]);
	CHECK(e[1] < 14.0, "svgf + TAA RMSE %.4f after 32 frames", e[1]);
}

/* A block (Le 4) moving right 2 px a frame over a wall (Le 0.25), both
 * black otherwise; the camera still. */
TEST(no_ghost)
{
	if (!have_gpu)
		SKIP("no Vulkan device");
	static float img[CW * CH * 4], truth[CW * CH * 4];
	const double wall = 0.25, block = 4.0;
	double t = tan(FOV * M_PI / 360.0), aspect = (double)CW / CH;
	double px = CW / (2.0 * t * aspect); /* pixels per unit at depth 1 */
	const uint32_t frames = 16;
	double speed = 2.0 / px * 30.0; /* units per second at 1/30 s a frame */
	char text[1024];
	snprintf(text, sizeof(text),
		 "camera position 0 0 0 target 0 0 -1 fov %g\n"
		 "material w diffuse 0 0 0 emission %g %g %g\n"
		 "material b diffuse 0 0 0 emission %g %g %g\n"
		 "mesh q quad\n"
		 "instance wall q w translate 0 0 -2 rotate 90 1 0 0 scale 8\n"
		 "instance blk q b translate %.9g 0 -1 rotate 90 1 0 0 scale %.9g 1 %.9g\n"
		 "key blk 0 0 0 0\nkey blk 1 %.9g 0 0\n",
		 FOV, wall, wall, wall, block, block, block, -20.0 / px, 12.0 / px, 16.0 / px, speed);
	arena_temp at = arena_temp_begin(&M.permanent);
	struct scene s;
	CHECK(parse(text, &s) == 0, "scene");
	s.time_step = 1.0f / 30.0f;
	struct render_options o = {.width = CW, .height = CH, .spp = 1, .bounces = 0, .seed = 2};
	test_svgf_set(&o, SVGF_MODE_SVGF, 0.2f, 5);
	int st = render_scene(&s, &o, frames, img);
	CHECK(st == 0, "svgf + TAA: %d", st);
	/* the truth: the last frame's time, box-filtered, converged (0 or Le a sample) */
	struct scene s1 = s;
	struct render_options ro = {.width = CW, .height = CH, .spp = 256, .bounces = 0, .accumulate = true};
	double t_last = (frames - 1) * s.time_step;
	if (st == 0) {
		st = render_truth(&s1, &ro, t_last, truth, sizeof(truth));
		CHECK(st == 0, "truth: %d", st);
	}
	arena_temp_end(at);
	if (st != 0)
		return;
	/* the block's columns now: where truth is brighter than the wall */
	int left = CW, right = -1, top = CH, bottom = -1;
	for (int y = 0; y < CH; y++)
		for (int x = 0; x < CW; x++)
			if (truth[(y * CW + x) * 4 + 1] > wall + 0.01) {
				left = x < left ? x : left;
				right = x > right ? x : right;
				top = y < top ? y : top;
				bottom = y > bottom ? y : bottom;
			}
	/* behind it: the rows it spans, from where it started to 2 px short of
	 * its trailing edge (the 3x3 clip box there still holds the block) */
	int start = (int)floor(CW / 2.0 - 20.0 - 6.0);
	double ghost = 0, lag = 0;
	uint32_t behind = 0, inside = 0;
	for (int y = top; y <= bottom; y++) {
		for (int x = start; x < left - 2; x++, behind++)
			ghost = fmax(ghost, fabs(img[(y * CW + x) * 4 + 1] - wall));
		if (y < top + 2 || y > bottom - 2)
			continue;
		for (int x = left + 2; x <= right - 2; x++, inside++)
			lag = fmax(lag, fabs(img[(y * CW + x) * 4 + 1] - block));
	}
	printf("    block at columns %d..%d, rows %d..%d after %u frames; behind it (%u px) worst |wall error| %.3g, "
	       "inside (%u px) worst |block error| %.3g (contrast %.2f)\n",
	       left, right, top, bottom, frames, behind, ghost, inside, lag, block - wall);
	CHECK(behind > 100 && inside > 20, "too few pixels: %u behind, %u inside", behind, inside);
	CHECK(ghost <= 0.01 * (block - wall), "a ghost behind the block: %.3g", ghost);
	CHECK(lag <= 0.01 * (block - wall), "the block lags: %.3g off", lag);
}

/* The edge profile of the block's rows: q(x) = (P(x) - wall) / contrast
 * averaged over rows y0..y1, and the discrete derivative d(x) = q(x) - q(x-1)
 * around the edge at column e (x in e-3..e+3; rising or, negated, falling):
 * its centroid (the edge's place) and variance (its width squared). */
static void
edge_moments(const float *img, int y0, int y1, int e, double wall, double contrast, bool falling, double *mu,
	     double *var)
{
	double q[8], m0 = 0, m1 = 0, m2 = 0;
	for (int k = 0; k < 8; k++) {
		int x = e - 4 + k;
		q[k] = 0;
		for (int y = y0; y <= y1; y++)
			q[k] += (img[(y * CW + x) * 4 + 1] - wall) / contrast / (y1 - y0 + 1);
	}
	for (int k = 1; k < 8; k++) {
		double d = (q[k] - q[k - 1]) * (falling ? -1 : 1);
		double x = e - 4 + k - 0.5; /* between the two columns */
		m0 += d;
		m1 += d * x;
		m2 += d * x * x;
	}
	*mu = m1 / m0;
	*var = m2 / m0 - *mu * *mu;
}

/* A block (Le 4) moving right 0.1 px a frame over a wall (Le 0.25), camera
 * still, bounces 0 (every sample is 0 or Le: the residual is the jitter's
 * sampling and TAA's). Where a pixel's jittered sample hits the wall its own
 * motion is 0; fetched by that, the history of the edge's pixels keeps
 * older coverage, and the edge trails by up to the history's mean age, 9
 * frames at alpha 0.1: 0.9 px. Fetched bilinearly at the fraction 0.1 every
 * frame, the history blurs by a variance 0.1 x 0.9 a frame until the 3x3
 * clip stops it. Behind the block (taa.comp's taa_motion) the bounds are
 * about twice the still block's residual (the jitter's 16 phases under
 * alpha 0.1: 0.08 px, 0.024 px^2): its place within 0.15 px of the
 * converged image's and its variance within 0.05 px^2 (measured: the own
 * motion 0.10 px and +0.058 px^2; the neighbour's, bilinear, 0.004 px and
 * +0.069; with Catmull-Rom 0.08 px and +0.030). Ahead of it each pixel
 * keeps its own motion and the lag its jitter allows: within 0.35 px
 * (measured 0.29), a third of the 0.9 px of a history that never moves. */
TEST(slow_edge_sharp)
{
	if (!have_gpu)
		SKIP("no Vulkan device");
	static float img[CW * CH * 4], truth[CW * CH * 4];
	const double wall = 0.25, block = 4.0, v = 0.1;
	double t = tan(FOV * M_PI / 360.0), aspect = (double)CW / CH;
	double px = CW / (2.0 * t * aspect); /* pixels per unit at depth 1 */
	const uint32_t frames = 40;
	for (int still = 1; still >= 0; still--) {
		char text[1024];
		double speed = still ? 0.0 : v / px * 30.0;
		snprintf(text, sizeof(text),
			 "camera position 0 0 0 target 0 0 -1 fov %g\n"
			 "material w diffuse 0 0 0 emission %g %g %g\n"
			 "material b diffuse 0 0 0 emission %g %g %g\n"
			 "mesh q quad\n"
			 "instance wall q w translate 0 0 -2 rotate 90 1 0 0 scale 8\n"
			 "instance blk q b translate %.9g 0 -1 rotate 90 1 0 0 scale %.9g 1 %.9g\n"
			 "key blk 0 0 0 0\nkey blk 4 %.9g 0 0\n",
			 FOV, wall, wall, wall, block, block, block, -2.37 / px, 12.0 / px, 16.0 / px, 4.0 * speed);
		arena_temp at = arena_temp_begin(&M.permanent);
		struct scene s;
		CHECK(parse(text, &s) == 0, "scene");
		s.time_step = 1.0f / 30.0f;
		struct render_options o = {.width = CW, .height = CH, .spp = 1, .bounces = 0, .seed = 4};
		test_svgf_set(&o, SVGF_MODE_SVGF, 0.2f, 5);
		int st = render_scene(&s, &o, frames, img);
		CHECK(st == 0, "svgf + TAA: %d", st);
		/* the truth: the last frame's time, box-filtered, converged */
		struct render_options ro = {.width = CW, .height = CH, .spp = 1024, .bounces = 0, .accumulate = true};
		double t_last = (frames - 1) * s.time_step;
		if (st == 0) {
			st = render_truth(&s, &ro, t_last, truth, sizeof(truth));
			CHECK(st == 0, "truth: %d", st);
		}
		arena_temp_end(at);
		if (st != 0)
			return;
		/* the edges: the first and last columns of the truth's middle row above half the contrast */
		int left = -1, right = -1, y0 = CH / 2 - 5, y1 = CH / 2 + 5;
		for (int x = 0; x < CW; x++)
			if (truth[(CH / 2 * CW + x) * 4 + 1] > wall + 0.5 * (block - wall)) {
				left = left < 0 ? x : left;
				right = x;
			}
		CHECK(left >= 4 && right + 4 < CW && right - left > 8, "the block's columns %d..%d", left, right);
		if (!(left >= 4 && right + 4 < CW && right - left > 8))
			return;
		for (int k = 0; k < 2; k++) {
			int e = k ? right + 1 : left;
			double mi, vi, mt, vt;
			edge_moments(img, y0, y1, e, wall, block - wall, k == 1, &mi, &vi);
			edge_moments(truth, y0, y1, e, wall, block - wall, k == 1, &mt, &vt);
			printf("    %s block, %s edge: at %.3f px (converged %.3f), variance %.3f px^2 (converged %.3f)\n",
			       still ? "still" : "moving", k ? "leading" : "trailing", mi, mt, vi, vt);
			if (!still && k == 0) {
				CHECK(fabs(mi - mt) <= 0.15, "the slow edge behind the block is %.3f px from its place",
				      fabs(mi - mt));
				CHECK(fabs(vi - vt) <= 0.05, "the slow edge behind the block: variance %.3f px^2 off",
				      fabs(vi - vt));
			}
			if (!still && k == 1)
				CHECK(fabs(mi - mt) <= 0.35, "the slow edge ahead of the block is %.3f px from its place",
				      fabs(mi - mt));
		}
	}
}

int
main(void)
{
	if (test_gpu_open(&M, 256, &G) != 0)
		return 1;
	have_gpu = true;
	RUN(edge_coverage_box);
	RUN(edge_coverage_gaussian);
	RUN(edge_coverage_none);
	RUN(same_seed_same_bytes);
	RUN(svgf_taa_converges);
	RUN(no_ghost);
	RUN(slow_edge_sharp);
	return test_gpu_close(&M, &G, "test_aa");
}
