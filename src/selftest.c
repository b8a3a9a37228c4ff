/* selftest.c: the power-on self-test (see selftest.h). */
#include "selftest.h"

#include "clock.h"
#include "err.h"
#include "json.h"
#include "meshgen.h"
#include "renderer.h"
#include "scene.h"
#include "sig.h"

#include <cglm/cglm.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* The cases, in the order they run. X(id, name): case_<id>() does the work.
 * The SVGF cases go in with svgf.c, one line each, before "memory":
 *   X(svgf_constant, "svgf-constant")  X(reprojection, "reprojection")
 * "memory" runs last so its high-water marks cover every render before it. */
#define SELFTEST_CASE_LIST(X)                                                \
	X(closed_sphere, "closed-sphere")                                    \
	X(cornell, "cornell")                                                \
	X(no_alloc, "no-alloc-after-warmup")                                 \
	X(memory, "memory")

/* Warm-up: every frame-in-flight slot recorded twice. Measured on lavapipe:
 * each slot's command buffer keeps its pool's memory after its first use, and
 * frame 1's recording holds 16 more allocations until slot 1 is re-recorded
 * at frame 3; from frame 3 on the heap is constant. */
#define WARMUP_FRAMES (3u * FRAME_LAG)
#define SETTLE_SAME 3     /* baseline: samples 1 ms apart that must agree */
#define SETTLE_MAX_MS 100 /* a transient comes back well within this, a leak never */
#define STEADY_FRAMES 20u /* frames that must add nothing */
#define CORNELL_FRAMES 8u /* accumulated: enough for the wall colours to stand out of the noise */
#define SPHERE_LE 2.0f
#define SPHERE_TOL 1e-5   /* no variance inside a closed sphere: only fp32 rounding */
#define BREAK_SCALE 1e3   /* FAUST_SELFTEST_BREAK: what a perturbed expectation is scaled by */

struct st_result {
	bool pass;
	char measured[320];
	char expected[256];
	char tolerance[96];
	double ms;
};

struct st_ctx {
	struct cli *c;
	struct mem *m;
	struct gpu *g;
	bool broken;               /* FAUST_SELFTEST_BREAK names the case that runs now */
	VkDeviceSize plan_bytes;   /* the memory case's device plan for --size */
};

typedef int (*st_fn)(struct st_ctx *x, struct st_result *r);

#define X(id, name) static int case_##id(struct st_ctx *x, struct st_result *r);
SELFTEST_CASE_LIST(X)
#undef X

static const struct {
	const char *name;
	st_fn fn;
} cases[] = {
#define X(id, name) {name, case_##id},
	SELFTEST_CASE_LIST(X)
#undef X
};

#define CASE_COUNT ((uint32_t)ARRAY_SIZE(cases))

static double
now_ms(void)
{
	return clock_now_s() * 1e3;
}

/* Renders frames frames of s; copies the linear output (rgba32f) to hdr and
 * the 8-bit output to ldr (either may be NULL). The renderer's arena use is
 * popped before returning. */
static int
render(struct st_ctx *x, const struct scene *s, const struct render_options *o, uint32_t frames, float *hdr,
       uint8_t *ldr)
{
	arena_temp t = arena_temp_begin(&x->m->permanent);
	struct renderer rd;
	int st = renderer_create(&rd, x->g, x->m, s, o);
	for (uint32_t f = 0; st == 0 && f < frames; f++)
		st = renderer_frame(&rd, f * s->time_step, f ? (f - 1) * s->time_step : 0);
	const uint8_t *l = NULL;
	const float *h = NULL;
	if (st == 0)
		st = renderer_read(&rd, &l, &h);
	size_t n = (size_t)o->width * o->height * 4;
	if (st == 0 && hdr && h)
		memcpy(hdr, h, sizeof(float) * n);
	if (st == 0 && ldr && l)
		memcpy(ldr, l, n);
	if (st == 0 || rd.init_done)
		renderer_destroy(&rd);
	arena_temp_end(t);
	return st;
}

/* >>closed sphere */

static double
geometric(double rho, uint32_t bounces)
{
	double sum = 0, p = 1;
	for (uint32_t k = 0; k <= bounces; k++, p *= rho)
		sum += p;
	return sum;
}

/* Every path hits the sphere at every bounce, so with Russian roulette off
 * each pixel is exactly Le * sum_{k=0..B} rho^k. */
static int
case_closed_sphere(struct st_ctx *x, struct st_result *r)
{
	const float rhos[2] = {0.5f, 0.8f};
	/* three different bounce counts, so that growth is always checked */
	uint32_t bmax = x->c->render.bounces > 2 ? x->c->render.bounces : 2;
	const uint32_t bounces[3] = {0, (bmax + 1) / 2, bmax};
	struct render_options o = x->c->render;
	o.accumulate = false;
	o.russian_roulette = false;
	o.nee = false; /* exact only when every path carries the same weight: NEE's light samples vary */
	uint32_t n = o.width * o.height;
	float *hdr = arena_push(&x->m->permanent, float, (size_t)n * 4);
	double worst = 0, worst_m = 0, worst_e = 0, worst_rho = 0;
	uint32_t worst_b = 0;
	bool grows = true;
	for (int i = 0; i < 2; i++) {
		struct scene s;
		scene_builtin_closed_sphere(&x->m->permanent, &s, rhos[i], SPHERE_LE);
		double prev = -1;
		for (int b = 0; b < 3; b++) {
			o.bounces = bounces[b];
			TRY(render(x, &s, &o, 1, hdr, NULL));
			double expect = SPHERE_LE * geometric(rhos[i], bounces[b]);
			if (x->broken)
				expect *= 1.0 + 1e-3;
			double sum[3] = {0, 0, 0};
			for (uint32_t p = 0; p < n; p++)
				for (uint32_t c = 0; c < 3; c++)
					sum[c] += hdr[p * 4 + c];
			for (uint32_t c = 0; c < 3; c++) {
				double mean = sum[c] / n, rel = fabs(mean - expect) / expect;
				if (rel >= worst) {
					worst = rel;
					worst_m = mean;
					worst_e = expect;
					worst_rho = rhos[i];
					worst_b = bounces[b];
				}
			}
			double mean = sum[0] / n;
			if (b > 0 && !(mean > prev))
				grows = false;
			prev = mean;
		}
	}
	r->pass = worst <= SPHERE_TOL && grows;
	snprintf(r->measured, sizeof(r->measured),
		 "worst relative error %.2e (rho %.1f, B %u: mean %.7f vs %.7f), %s with B", worst, worst_rho,
		 worst_b, worst_m, worst_e, grows ? "grows" : "does NOT grow");
	snprintf(r->expected, sizeof(r->expected),
		 "mean = Le*sum_{k=0..B} rho^k, Le %.1f, rho 0.5 and 0.8, B %u,%u,%u, growing with B",
		 (double)SPHERE_LE, bounces[0], bounces[1], bounces[2]);
	snprintf(r->tolerance, sizeof(r->tolerance), "%.0e relative", SPHERE_TOL);
	return 0;
}

/* >>cornell */

/* mean of channel c over [x0,x1)x[y0,y1) of a w-wide rgba image */
static double
region(const float *hdr, uint32_t w, uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1, uint32_t c)
{
	double s = 0;
	for (uint32_t y = y0; y < y1; y++)
		for (uint32_t xx = x0; xx < x1; xx++)
			s += hdr[((size_t)y * w + xx) * 4 + c];
	return s / ((double)(x1 - x0) * (y1 - y0));
}

static int
case_cornell(struct st_ctx *x, struct st_result *r)
{
	struct render_options o = x->c->render;
	o.accumulate = true;
	o.seed = 0;
	if (o.bounces == 0)
		o.bounces = 1; /* the walls are lit by one bounce; with none they are black */
	uint32_t w = o.width, h = o.height;
	size_t n = (size_t)w * h * 4;
	arena *a = &x->m->permanent;
	uint8_t *ldr_a = arena_push(a, uint8_t, n), *ldr_b = arena_push(a, uint8_t, n);
	uint8_t *ldr_c = arena_push(a, uint8_t, n);
	float *hdr = arena_push(a, float, n);
	struct scene s;
	scene_builtin_cornell(a, &s);
	TRY(render(x, &s, &o, CORNELL_FRAMES, hdr, ldr_a));
	TRY(render(x, &s, &o, CORNELL_FRAMES, NULL, ldr_b));
	o.seed = 7;
	TRY(render(x, &s, &o, CORNELL_FRAMES, NULL, ldr_c));
	size_t same_diff = 0, seed_diff = 0;
	for (size_t i = 0; i < n; i++) {
		same_diff += ldr_a[i] != ldr_b[i];
		seed_diff += ldr_a[i] != ldr_c[i];
	}
	/* the left wall (x from 15% to 25% of the width) is red, the right green */
	uint32_t x0 = w * 15 / 100, x1 = w * 25 / 100, y0 = h * 3 / 10, y1 = h * 7 / 10;
	if (x1 <= x0)
		x1 = x0 + 1;
	if (y1 <= y0)
		y1 = y0 + 1;
	double lr = region(hdr, w, x0, y0, x1, y1, 0), lg = region(hdr, w, x0, y0, x1, y1, 1);
	double rr = region(hdr, w, w - x1, y0, w - x0, y1, 0), rg = region(hdr, w, w - x1, y0, w - x0, y1, 1);
	double left = lr / fmax(lg, 1e-9), right = rg / fmax(rr, 1e-9);
	/* the brightest block (2x1 at 64x48, smaller than the light at any
	 * size) is at the light, in the top sixth */
	uint32_t bw = w / 32 ? w / 32 : 1, bh = h / 48 ? h / 48 : 1;
	double best = -1;
	uint32_t by = 0;
	for (uint32_t y = 0; y + bh <= h; y += bh)
		for (uint32_t xx = 0; xx + bw <= w; xx += bw) {
			double v = region(hdr, w, xx, y, xx + bw, y + bh, 1);
			if (v > best) {
				best = v;
				by = y;
			}
		}
	double k = x->broken ? BREAK_SCALE : 1.0;
	double want_left = 2.0 * k, want_right = 1.5 * k, want_light = 5.0 * k;
	uint32_t want_row = h / 6 > 2 ? h / 6 : 2;
	r->pass = same_diff == 0 && seed_diff > 0 && left > want_left && right > want_right && by < want_row &&
		  best > want_light;
	snprintf(r->measured, sizeof(r->measured),
		 "same seed %zu bytes differ, seed 7 %zu bytes differ, left wall R/G %.2f, right wall G/R %.2f, "
		 "brightest block row %u (G %.2f)",
		 same_diff, seed_diff, left, right, by, best);
	snprintf(r->expected, sizeof(r->expected),
		 "0 differ, >0 differ, R/G > %g, G/R > %g, row < %u (G > %g)", want_left, want_right, want_row,
		 want_light);
	snprintf(r->tolerance, sizeof(r->tolerance), "bytes exact; %u frames x %u spp, %u bounces, %ux%u blocks",
		 CORNELL_FRAMES, o.spp, o.bounces, bw, bh);
	return 0;
}

/* >>no allocation after warm-up */

struct alloc_snapshot {
	size_t permanent_pos;
	size_t live, current;
	uint64_t allocs, frees;
};

/* Waits until no frame is in flight and the driver heap has settled:
 * lavapipe's queue thread frees a submit's last allocation (one, 192 B)
 * just after vkDeviceWaitIdle returns, so one sample can catch it live.
 * Without want: until SETTLE_SAME samples 1 ms apart agree. With want (the
 * baseline): until the heap equals it, for at most SETTLE_MAX_MS; a leak
 * never comes back, a transient does. *settles counts the waits for want. */
static int
snapshot(struct st_ctx *x, struct alloc_snapshot *s, const struct alloc_snapshot *want, uint32_t *settles)
{
	VK_CHECK(vkDeviceWaitIdle(x->g->device));
	const struct heap_stats *h = &x->m->driver.stats;
	size_t live = h->live, current = h->current;
	uint32_t same = 0;
	for (uint32_t ms = 0; ms < SETTLE_MAX_MS; ms++) {
		if (want ? live == want->live && current == want->current : same + 1 >= SETTLE_SAME)
			break;
		struct timespec ts = {0, 1000000};
		nanosleep(&ts, NULL);
		same = h->live == live && h->current == current ? same + 1 : 0;
		live = h->live;
		current = h->current;
		if (ms == 0 && want)
			(*settles)++;
	}
	s->permanent_pos = x->m->permanent.pos;
	s->live = live;
	s->current = current;
	s->allocs = h->allocs;
	s->frees = h->frees;
	return 0;
}

static int
case_no_alloc(struct st_ctx *x, struct st_result *r)
{
	struct scene s;
	scene_builtin_cornell(&x->m->permanent, &s);
	arena_temp t = arena_temp_begin(&x->m->permanent);
	struct renderer rd;
	/* whole frames: on a slow device (the virtual board) the trace is split
	 * into tiles once its timing is known, after warm-up, and lavapipe's live
	 * allocations follow the submission pattern */
	struct render_options o = x->c->render;
	o.trace_whole = true;
	int st = renderer_create(&rd, x->g, x->m, &s, &o);
	struct alloc_snapshot w = {0}, a = {0}, q = {0};
	uint32_t settles = 0, changed = 0, f = 0;
	size_t live_lo = SIZE_MAX, live_hi = 0, cur_lo = SIZE_MAX, cur_hi = 0;
	for (; st == 0 && f < WARMUP_FRAMES + STEADY_FRAMES; f++) {
		st = renderer_frame(&rd, f * s.time_step, f ? (f - 1) * s.time_step : 0);
		if (st != 0 || f + 2 < WARMUP_FRAMES)
			continue;
		st = snapshot(x, &q, f + 1 > WARMUP_FRAMES ? &a : NULL, &settles);
		if (f + 2 == WARMUP_FRAMES) {
			w = q; /* after WARMUP_FRAMES - 1 frames: shown, not judged */
		} else if (f + 1 == WARMUP_FRAMES) {
			a = q;
		} else {
			changed += q.permanent_pos != a.permanent_pos || q.live != a.live || q.current != a.current;
			live_lo = q.live < live_lo ? q.live : live_lo;
			live_hi = q.live > live_hi ? q.live : live_hi;
			cur_lo = q.current < cur_lo ? q.current : cur_lo;
			cur_hi = q.current > cur_hi ? q.current : cur_hi;
		}
	}
	if (st == 0 || rd.init_done)
		renderer_destroy(&rd);
	arena_temp_end(t);
	TRY(st);
	long long dpos = (long long)q.permanent_pos - (long long)a.permanent_pos;
	unsigned long long dalloc = (unsigned long long)(q.allocs - a.allocs);
	uint32_t want = x->broken ? 1 : 0;
	r->pass = dpos == 0 && changed == want;
	snprintf(r->measured, sizeof(r->measured),
		 "%u of %u frames changed it: permanent arena %+lld B, driver heap live %zu..%zu (from %zu), "
		 "current %zu..%zu B (from %zu); %.1f alloc+free pairs per frame; %u samples waited for a transient; "
		 "after %u frames live was %zu",
		 changed, STEADY_FRAMES, dpos, live_lo, live_hi, a.live, cur_lo, cur_hi, a.current,
		 (double)dalloc / STEADY_FRAMES, settles, WARMUP_FRAMES - 1, w.live);
	snprintf(r->expected, sizeof(r->expected),
		 "%u frames changed it after %u warm-up frames (arena +0 B, live and current constant)", want,
		 WARMUP_FRAMES);
	snprintf(r->tolerance, sizeof(r->tolerance), "exact");
	return 0;
}

/* >>memory */

static int
case_memory(struct st_ctx *x, struct st_result *r)
{
	struct mem *m = x->m;
	/* --arena-mib plan: the arena the renders above needed (the last case:
	 * they are the set-up); the plan below runs inside it */
	mem_fit(m, 0, 0);
	struct scene s;
	scene_builtin_cornell(&m->permanent, &s);
	arena_temp t = arena_temp_begin(&m->permanent);
	struct renderer rd;
	int st = renderer_plan_only(&rd, x->g, m, &s, &x->c->render);
	VkDeviceSize plan = 0;
	for (uint32_t i = 0; st == 0 && i < rd.gm.block_count; i++)
		plan += rd.gm.blocks[i].size;
	if (st == 0)
		renderer_destroy(&rd);
	arena_temp_end(t);
	TRY(st);
	x->plan_bytes = plan;
	const struct heap_stats *h = &m->driver.stats;
	double k = x->broken ? 1.0 / BREAK_SCALE : 1.0; /* broken: a capacity 1000 times smaller */
	VkDeviceSize budget = x->c->render.device_budget;
	double pcap = (double)m->permanent.cap * k, fcap = (double)m->frame.cap * k;
	double hcap = (double)h->capacity * k, bcap = (double)budget * k;
	r->pass = (double)m->permanent.peak < pcap && (double)m->frame.peak < fcap && (double)h->peak < hcap &&
		  h->failures == 0 && (budget == 0 || (double)plan <= bcap);
	char bud[48];
	if (budget)
		snprintf(bud, sizeof(bud), "<= %.0f B budget", bcap);
	else
		snprintf(bud, sizeof(bud), "any (no --budget-mib)");
	snprintf(r->measured, sizeof(r->measured),
		 "permanent peak %zu B, frame peak %zu B, driver heap peak %zu B, %llu failed allocs, "
		 "device plan %llu B",
		 m->permanent.peak, m->frame.peak, h->peak, (unsigned long long)h->failures,
		 (unsigned long long)plan);
	snprintf(r->expected, sizeof(r->expected), "< %.0f B, < %.0f B, < %.0f B, 0, %s", pcap, fcap, hcap, bud);
	snprintf(r->tolerance, sizeof(r->tolerance), "strictly below capacity");
	return 0;
}

/* >>report */

static void
print_line(const char *name, const struct st_result *r)
{
	printf("%s %s: measured %s, expected %s (tolerance %s), %.0f ms\n", r->pass ? "PASS" : "FAIL", name,
	       r->measured, r->expected, r->tolerance, r->ms);
	fflush(stdout);
}

static void
print_json(const struct st_ctx *x, const struct st_result *res, double total_ms, uint32_t passed)
{
	const struct mem *m = x->m;
	const struct heap_stats *h = &m->driver.stats;
	const struct render_options *o = &x->c->render;
	struct json_writer w;
	json_init(&w, stdout);
	json_object(&w, 0);
	json_kv_string(&w, "device", x->g->props.deviceName);
	json_kv_uint(&w, "width", o->width);
	json_kv_uint(&w, "height", o->height);
	json_kv_uint(&w, "spp", o->spp);
	json_kv_uint(&w, "bounces", o->bounces);
	json_key(&w, "cases");
	json_array(&w, 0);
	for (uint32_t i = 0; i < CASE_COUNT; i++) {
		json_object(&w, 0);
		json_kv_string(&w, "name", cases[i].name);
		json_kv_bool(&w, "pass", res[i].pass);
		json_kv_string(&w, "measured", res[i].measured);
		json_kv_string(&w, "expected", res[i].expected);
		json_kv_string(&w, "tolerance", res[i].tolerance);
		json_kv_double(&w, "ms", res[i].ms, "%.1f");
		json_end(&w);
	}
	json_end(&w);
	json_kv_double(&w, "total_ms", total_ms, "%.1f");
	json_key(&w, "memory");
	json_object(&w, 0);
	json_kv_uint(&w, "permanent_peak", m->permanent.peak);
	json_kv_uint(&w, "permanent_cap", m->permanent.cap);
	json_kv_uint(&w, "frame_peak", m->frame.peak);
	json_kv_uint(&w, "frame_cap", m->frame.cap);
	json_kv_uint(&w, "driver_heap_peak", h->peak);
	json_kv_uint(&w, "driver_heap_cap", h->capacity);
	json_kv_uint(&w, "driver_heap_live", h->live);
	json_kv_uint(&w, "device_plan_bytes", x->plan_bytes);
	json_kv_uint(&w, "device_budget_bytes", o->device_budget);
	json_end(&w);
	json_kv_uint(&w, "validation_errors", x->g->validation_errors);
	json_kv_uint(&w, "passed", passed);
	json_kv_uint(&w, "failed", CASE_COUNT - passed);
	json_finish(&w);
}

int
selftest_run(struct cli *c, struct mem *m, struct gpu *g)
{
	const char *brk = getenv("FAUST_SELFTEST_BREAK");
	if (brk && *brk) {
		bool known = false;
		for (uint32_t i = 0; i < CASE_COUNT; i++)
			known = known || strcmp(brk, cases[i].name) == 0;
		if (!known)
			return err_fail(FAUST_EXIT_USAGE, "FAUST_SELFTEST_BREAK=%s: no such case", brk);
	}
	struct st_ctx x = {.c = c, .m = m, .g = g};
	struct st_result *res = arena_push(&m->permanent, struct st_result, CASE_COUNT);
	const struct render_options *o = &c->render;
	if (!c->json) {
		printf("faust selftest: %s, %ux%u, %u spp, %u bounces, %u cases\n", g->props.deviceName, o->width,
		       o->height, o->spp, o->bounces, CASE_COUNT);
		fflush(stdout);
	}
	double start = now_ms();
	uint32_t passed = 0;
	for (uint32_t i = 0; i < CASE_COUNT; i++) {
		struct st_result *r = &res[i];
		x.broken = brk && strcmp(brk, cases[i].name) == 0;
		arena_temp t = arena_temp_begin(&m->permanent);
		double t0 = now_ms();
		int st = cases[i].fn(&x, r);
		r->ms = now_ms() - t0;
		arena_temp_end(t);
		if (st == FAUST_EXIT_STOPPED) {
			fprintf(stderr, "faust: selftest: stopped by %s in case %s, %u of %u cases done (%u passed)\n",
				sig_name(sig_stop()), cases[i].name, i, CASE_COUNT, passed);
			return st;
		}
		if (st != 0) {
			r->pass = false;
			snprintf(r->measured, sizeof(r->measured), "error (exit code %d, see the message above)", st);
			if (!r->expected[0])
				snprintf(r->expected, sizeof(r->expected), "no error");
			if (!r->tolerance[0])
				snprintf(r->tolerance, sizeof(r->tolerance), "none");
		}
		passed += r->pass;
		if (!c->json)
			print_line(cases[i].name, r);
	}
	double total = now_ms() - start;
	if (c->json) {
		print_json(&x, res, total, passed);
	} else {
		const struct heap_stats *h = &m->driver.stats;
		printf("total: %.2f s\n", total * 1e-3);
		printf("memory: permanent arena peak %zu / %zu B, frame arena peak %zu / %zu B, "
		       "driver heap peak %zu / %zu B (live %zu), device plan %llu B",
		       m->permanent.peak, m->permanent.cap, m->frame.peak, m->frame.cap, h->peak, h->capacity,
		       h->live, (unsigned long long)x.plan_bytes);
		if (o->device_budget)
			printf(" (budget %llu B)\n", (unsigned long long)o->device_budget);
		else
			printf(" (no budget)\n");
		printf("selftest: %u passed, %u failed\n", passed, CASE_COUNT - passed);
	}
	return passed == CASE_COUNT ? 0 : FAUST_EXIT_FAIL;
}
