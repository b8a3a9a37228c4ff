/* test_memreport: the memory plan without allocating, on lavapipe with
 * validation on. The plan must scale exactly with the pixel count where it
 * depends on the size, and must equal, byte for byte, what gpumem_allocate()
 * then allocates. */
#include "err.h"
#include "gpu.h"
#include "memreport.h"
#include "renderer.h"
#include "scene.h"
#include "shared.h"
#include "support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static struct mem m;
static struct gpu g;
static struct scene cornell;

static struct render_options
opts(uint32_t w, uint32_t h)
{
	struct render_options o = {0};
	o.width = w;
	o.height = h;
	o.spp = PT_DEFAULT_SPP;
	o.bounces = PT_DEFAULT_BOUNCES;
	return o;
}

/* A plan's report, copied out (the plan is destroyed before return). */
static int
plan(uint32_t w, uint32_t h, bool accumulate, struct memreport *rep)
{
	memset(rep, 0, sizeof(*rep));
	struct render_options o = opts(w, h);
	o.accumulate = accumulate;
	struct renderer r;
	int st = renderer_plan_only(&r, &g, &m, &cornell, &o);
	if (st != 0)
		return st;
	CHECK(!r.gm.allocated, "plan-only allocated memory");
	for (uint32_t i = 0; i < r.gm.block_count; i++)
		CHECK(r.gm.blocks[i].memory == VK_NULL_HANDLE, "block %u has device memory", i);
	memreport_collect(rep, &m.permanent, &r.gm, &m, "plan", cornell.name, w, h, 0);
	renderer_destroy(&r);
	return 0;
}

static const struct memreport_res *
find(const struct memreport *rep, const char *name)
{
	for (uint32_t i = 0; i < rep->res_count; i++)
		if (strcmp(rep->res[i].name, name) == 0)
			return &rep->res[i];
	return NULL;
}

static bool
is_size_dependent(const char *name, bool accumulate)
{
	static const char *const always[] = {"radiance", "resolved", "output", "readback rgba8",
					     "readback rgba32f"};
	for (size_t i = 0; i < ARRAY_SIZE(always); i++)
		if (strcmp(name, always[i]) == 0)
			return true;
	return accumulate && (strcmp(name, "accumulation sum") == 0 ||
			      strcmp(name, "accumulation compensation") == 0);
}

/* a at wa*ha, b at wb*hb: every resource either keeps its size or scales
 * exactly with the pixel count; the ones that must scale do. */
static void
check_scaling(bool accumulate)
{
	const uint32_t wa = 160, ha = 120, wb = 640, hb = 360; /* 12x the pixels */
	struct memreport a, b;
	CHECK(plan(wa, ha, accumulate, &a) == 0, "plan %ux%u failed", wa, ha);
	CHECK(plan(wb, hb, accumulate, &b) == 0, "plan %ux%u failed", wb, hb);
	CHECK(a.res_count == b.res_count && a.res_count > 10, "resource counts %u, %u", a.res_count, b.res_count);
	const uint64_t pa = (uint64_t)wa * ha, pb = (uint64_t)wb * hb;
	uint32_t scaled = 0;
	for (uint32_t i = 0; i < a.res_count; i++) {
		const struct memreport_res *ra = &a.res[i];
		const struct memreport_res *rb = find(&b, ra->name);
		CHECK(rb != NULL, "'%s' missing at %ux%u", ra->name, wb, hb);
		if (!rb)
			continue;
		if (is_size_dependent(ra->name, accumulate)) {
			scaled++;
			/* exact: bytes / pixels is the same at both sizes */
			CHECK(ra->bytes * pb == rb->bytes * pa, "'%s': %llu B at %ux%u, %llu B at %ux%u", ra->name,
			      (unsigned long long)ra->bytes, wa, ha, (unsigned long long)rb->bytes, wb, hb);
			if (ra->is_image)
				CHECK(ra->width == wa && ra->height == ha && rb->width == wb && rb->height == hb,
				      "'%s' extent %ux%u / %ux%u", ra->name, ra->width, ra->height, rb->width, rb->height);
		} else {
			CHECK(ra->bytes == rb->bytes, "'%s' changed with the size: %llu -> %llu B", ra->name,
			      (unsigned long long)ra->bytes, (unsigned long long)rb->bytes);
		}
	}
	CHECK(scaled == (accumulate ? 7u : 5u), "%u size-dependent resources", scaled);
	/* the fp32 readback is w*h*16 bytes, the rgba8 one w*h*4: by definition */
	const struct memreport_res *hdr = find(&a, "readback rgba32f"), *ldr = find(&a, "readback rgba8");
	CHECK(hdr && hdr->bytes == pa * 16, "readback rgba32f");
	CHECK(ldr && ldr->bytes == pa * 4, "readback rgba8");
	/* per-pass sums: the fixed passes keep their bytes */
	CHECK(a.total.pass_bytes[GPUMEM_PASS_GEOMETRY] == b.total.pass_bytes[GPUMEM_PASS_GEOMETRY], "geometry");
	CHECK(a.total.pass_bytes[GPUMEM_PASS_ACCEL] == b.total.pass_bytes[GPUMEM_PASS_ACCEL], "accel");
	CHECK(b.total.pass_bytes[GPUMEM_PASS_OUTPUT] > a.total.pass_bytes[GPUMEM_PASS_OUTPUT], "output grows");
}

TEST(plan_scales_with_pixels)
{
	check_scaling(false);
}

TEST(plan_scales_with_pixels_accumulating)
{
	check_scaling(true);
}

/* What holds on every device: an image never takes less than its texels
 * (width x height x the format's bytes), and without the driver's padding
 * over them (NVIDIA's row, tile and page alignment) the used bytes are
 * affine in the pixel count: three sizes on one line. Where the driver
 * pads nothing (lavapipe) the raw bytes are, exactly. memreport's
 * per-pixel figures and fixed part, taken the same way, agree across sizes. */
TEST(plan_total_is_affine_in_pixels)
{
	struct memreport r[3];
	const uint32_t w[3] = {64, 320, 1280}, h[3] = {64, 240, 720};
	VkDeviceSize texel_used[3];
	for (int k = 0; k < 3; k++) {
		CHECK(plan(w[k], h[k], false, &r[k]) == 0, "plan");
		VkDeviceSize pad = 0;
		for (uint32_t i = 0; i < r[k].res_count; i++) {
			const struct memreport_res *x = &r[k].res[i];
			if (!x->is_image || x->dropped)
				continue;
			VkDeviceSize texels = (VkDeviceSize)memreport_format_bytes(x->format) * x->width * x->height;
			CHECK(texels > 0, "'%s': format %s has no size in memreport's list", x->name,
			      memreport_format_name(x->format));
			CHECK(x->bytes >= texels, "'%s' at %ux%u: %llu B for %llu B of texels", x->name, w[k], h[k],
			      (unsigned long long)x->bytes, (unsigned long long)texels);
			pad += memreport_padding(true, x->format, x->width, x->height, x->bytes);
		}
		CHECK(pad == r[k].total.padding, "padding %llu, the report's %llu", (unsigned long long)pad,
		      (unsigned long long)r[k].total.padding);
		texel_used[k] = r[k].total.used - pad;
	}
	uint64_t p1 = 64 * 64, p2 = 320 * 240, p3 = 1280 * 720;
	uint64_t d2 = texel_used[1] - texel_used[0], d3 = texel_used[2] - texel_used[0];
	CHECK(d2 * (p3 - p1) == d3 * (p2 - p1), "texel bytes not affine: +%llu, +%llu", (unsigned long long)d2,
	      (unsigned long long)d3);
	/* per pixel: radiance 16, resolved 16, output 4 (images), readbacks
	 * 4 + 16: 56 bytes */
	CHECK(d2 == (p2 - p1) * 56, "%llu bytes for %llu more pixels", (unsigned long long)d2,
	      (unsigned long long)(p2 - p1));
	/* a driver whose padding does not change with the size (lavapipe pads
	 * only the 1x1 placeholders, to 256 B): the raw bytes are affine too */
	bool exact = r[0].total.padding == r[1].total.padding && r[1].total.padding == r[2].total.padding;
	if (exact)
		CHECK(r[1].total.used - r[0].total.used == d2 && r[2].total.used - r[0].total.used == d3,
		      "an exact driver's raw bytes are not the texels'");
	printf("    image padding at 64x64, 320x240, 1280x720: %llu, %llu, %llu B%s\n",
	       (unsigned long long)r[0].total.padding, (unsigned long long)r[1].total.padding,
	       (unsigned long long)r[2].total.padding, exact ? " (the same at every size)" : "");
	for (uint32_t i = 0; i < r[2].type_count; i++)
		CHECK(r[2].types[i].size >= r[2].types[i].peak && r[2].types[i].lost == r[2].types[i].size - r[2].types[i].peak,
		      "type %u: size %llu used %llu", r[2].types[i].type, (unsigned long long)r[2].types[i].size,
		      (unsigned long long)r[2].types[i].used);
	/* memreport's scaling from 320x240 and from 1280x720 (each against its
	 * 2W x 2H plan): the same B/px, the same fixed part, to a byte */
	struct render_options o1 = opts(320, 240), o2 = opts(1280, 720);
	CHECK(memreport_scale(&r[1], &g, &m, &cornell, &o1) == 0 && memreport_scale(&r[2], &g, &m, &cornell, &o2) == 0,
	      "memreport_scale");
	const struct memreport_scaling *a = &r[1].scaling, *b = &r[2].scaling;
	CHECK(fabs(a->sum_per_pixel - 56.0) < 1e-9 && fabs(b->sum_per_pixel - 56.0) < 1e-9, "sum B/px %.3f, %.3f",
	      a->sum_per_pixel, b->sum_per_pixel);
	CHECK(fabs(a->plan_per_pixel - b->plan_per_pixel) < 0.05, "plan B/px %.3f at 320x240, %.3f at 1280x720",
	      a->plan_per_pixel, b->plan_per_pixel);
	CHECK(fabs(a->fixed - b->fixed) < 65536.0, "fixed part %.0f B from 320x240, %.0f B from 1280x720", a->fixed,
	      b->fixed);
}

/* The plan is what gets allocated: block sizes, types and every offset. */
TEST(plan_equals_actual)
{
	const uint32_t w = 96, h = 64;
	struct render_options o = opts(w, h);
	struct renderer r;
	CHECK(renderer_plan_only(&r, &g, &m, &cornell, &o) == 0, "plan");
	struct gpumem_block blocks[VK_MAX_MEMORY_TYPES];
	uint32_t nb = r.gm.block_count;
	memcpy(blocks, r.gm.blocks, sizeof(blocks));
	struct memreport planned;
	memreport_collect(&planned, &m.permanent, &r.gm, &m, "plan", cornell.name, w, h, 0);
	renderer_destroy(&r);

	int st = renderer_create(&r, &g, &m, &cornell, &o);
	CHECK(st == 0, "renderer_create: %d", st);
	if (st != 0)
		return;
	CHECK(r.gm.allocated, "not allocated");
	CHECK(r.gm.block_count == nb, "%u blocks allocated, %u planned", r.gm.block_count, nb);
	for (uint32_t i = 0; i < nb && i < r.gm.block_count; i++) {
		const struct gpumem_block *pb = &blocks[i], *ab = &r.gm.blocks[i];
		CHECK(ab->memory != VK_NULL_HANDLE, "block %u not allocated", i);
		CHECK(pb->type == ab->type && pb->size == ab->size && pb->used == ab->used &&
			      pb->resources == ab->resources,
		      "block %u: planned type %u %llu B, allocated type %u %llu B", i, pb->type,
		      (unsigned long long)pb->size, ab->type, (unsigned long long)ab->size);
	}
	struct memreport actual;
	memreport_collect(&actual, &m.permanent, &r.gm, &m, "allocated", cornell.name, w, h, 0);
	CHECK(actual.res_count == planned.res_count, "%u resources, %u planned", actual.res_count,
	      planned.res_count);
	for (uint32_t i = 0; i < actual.res_count && i < planned.res_count; i++) {
		const struct memreport_res *p = &planned.res[i], *a = &actual.res[i];
		CHECK(strcmp(p->name, a->name) == 0 && p->offset == a->offset && p->bytes == a->bytes &&
			      p->type == a->type,
		      "'%s' planned at %llu (%llu B), allocated '%s' at %llu (%llu B)", p->name,
		      (unsigned long long)p->offset, (unsigned long long)p->bytes, a->name,
		      (unsigned long long)a->offset, (unsigned long long)a->bytes);
	}
	CHECK(actual.total.blocks == planned.total.blocks && actual.total.used == planned.total.used,
	      "totals %llu/%llu vs %llu/%llu", (unsigned long long)actual.total.blocks,
	      (unsigned long long)actual.total.used, (unsigned long long)planned.total.blocks,
	      (unsigned long long)planned.total.used);
	renderer_destroy(&r);
}

/* Walks a laid-out plan: two resources at common bytes of one block are
 * never live in the same step (and neither lives across frames); the
 * plan's peak lies between what one step holds and the sum of sizes.
 * Returns how many resources share memory. */
static uint32_t
check_sharing(const struct gpumem *gm, const char *what)
{
	uint32_t shared = 0;
	for (uint32_t i = 0; i < gm->count; i++) {
		const struct gpumem_res *a = &gm->res[i];
		bool any = false;
		for (uint32_t k = 0; k < gm->count && !a->dropped; k++) {
			const struct gpumem_res *b = &gm->res[k];
			if (k == i || b->dropped || a->type != b->type || a->offset >= b->offset + b->req.size ||
			    b->offset >= a->offset + a->req.size)
				continue;
			any = true;
			CHECK(!gpumem_overlap(a, b), "%s: '%s' (%s..%s%s) and '%s' (%s..%s%s) share bytes and a step", what,
			      a->name, gpumem_step_name(a->first), gpumem_step_name(a->last), a->frames ? ", frames" : "",
			      b->name, gpumem_step_name(b->first), gpumem_step_name(b->last), b->frames ? ", frames" : "");
		}
		CHECK(any == a->shared, "%s: '%s' shared flag %d, overlaps %d", what, a->name, a->shared, any);
		shared += any;
	}
	for (uint32_t i = 0; i < gm->block_count; i++) {
		const struct gpumem_block *b = &gm->blocks[i];
		CHECK(b->peak <= b->size && b->size <= b->used + 4096u * b->resources,
		      "%s: block %u peak %llu, size %llu, sum %llu", what, i, (unsigned long long)b->peak,
		      (unsigned long long)b->size, (unsigned long long)b->used);
		/* the peak is what the busiest step holds: recount it */
		VkDeviceSize worst = 0;
		for (uint32_t s = 0; s < GPUMEM_STEP_COUNT; s++) {
			VkDeviceSize live = 0;
			for (uint32_t k = 0; k < gm->count; k++) {
				const struct gpumem_res *r = &gm->res[k];
				bool in = !r->dropped && r->type == b->type && (r->frames || (r->first <= s && s <= r->last));
				live += in ? r->req.size : 0;
			}
			worst = live > worst ? live : worst;
		}
		CHECK(worst == b->peak, "%s: block %u peak %llu, recounted %llu", what, i, (unsigned long long)b->peak,
		      (unsigned long long)worst);
	}
	return shared;
}

static const struct gpumem_res *
find_res(const struct gpumem *gm, const char *name)
{
	for (uint32_t i = 0; i < gm->count; i++)
		if (strcmp(gm->res[i].name, name) == 0)
			return &gm->res[i];
	return NULL;
}

/* Every mode and G-buffer source, split or not, read back or not. */
TEST(shared_memory_is_never_live_twice)
{
	for (uint32_t mode = 0; mode < 3; mode++)
		for (uint32_t gb = 0; gb < 2; gb++)
			for (uint32_t split = 0; split < 2; split++) {
				struct render_options o = opts(160, 120);
				o.mode = mode;
				o.gbuffer = gb;
				o.split_lighting = split;
				o.no_readback = split; /* both ways, without doubling the cases */
				o.iterations = 5;
				o.history_tap = 1;
				char what[64];
				snprintf(what, sizeof(what), "mode %u gbuffer %u split %u", mode, gb, split);
				struct renderer r;
				CHECK(renderer_plan_only(&r, &g, &m, &cornell, &o) == 0, "%s: plan", what);
				uint32_t shared = check_sharing(&r.gm, what);
				/* SVGF's per-frame images take over the radiance's memory after the temporal pass */
				if (mode != SVGF_MODE_RAW)
					CHECK(shared >= 3, "%s: only %u resources share memory", what, shared);
				renderer_destroy(&r);
			}
}

/* Only what a run uses: no readback buffers for the kiosk (run, bench), a
 * 1x1 linear result and no antialiased image (resolve tonemaps TAA's
 * history of the frame); the traced G-buffer plans no raster depth; no
 * plan has albedo or emission images (the id's material); unsplit, no
 * indirect radiance. */
TEST(per_run_resources)
{
	for (int kiosk = 0; kiosk < 2; kiosk++) {
		struct render_options o = opts(160, 120);
		o.mode = SVGF_MODE_SVGF;
		o.gbuffer = kiosk ? GBUFFER_TRACE : GBUFFER_RASTER;
		o.no_readback = kiosk;
		o.taa = TAA_ON;
		struct renderer r;
		CHECK(renderer_plan_only(&r, &g, &m, &cornell, &o) == 0, "plan");
		const struct gpumem_res *ldr = find_res(&r.gm, "readback rgba8"), *hdr = find_res(&r.gm, "readback rgba32f");
		const struct gpumem_res *lin = find_res(&r.gm, "resolved"), *z = find_res(&r.gm, "G-buffer depth D32");
		const struct gpumem_res *aa = find_res(&r.gm, "antialiased");
		CHECK(!find_res(&r.gm, "G-buffer albedo") && !find_res(&r.gm, "G-buffer emission"), "albedo, emission images");
		if (kiosk) {
			CHECK(!ldr && !hdr, "the kiosk plans readback buffers");
			CHECK(lin && lin->width == 1 && lin->height == 1, "the kiosk plans a full linear result");
			CHECK(!z, "the traced G-buffer plans the raster depth");
			CHECK(!aa && r.resolve_in == r.taa.hist_new, "the kiosk plans an antialiased image");
		} else {
			CHECK(ldr && hdr && ldr->size == 160 * 120 * 4 && hdr->size == 160 * 120 * 16, "readback buffers");
			CHECK(lin && lin->width == 160, "linear result");
			CHECK(z && z->format == VK_FORMAT_D32_SFLOAT, "the raster G-buffer's depth");
			CHECK(aa && aa->format == VK_FORMAT_R32G32B32A32_SFLOAT && r.resolve_in != r.taa.hist_new,
			      "readback: an fp32 antialiased image");
		}
		CHECK(!find_res(&r.gm, "radiance indirect"), "unsplit plans the indirect radiance");
		/* the upload's staging buffers (both tracers') live in the upload only */
		for (uint32_t t = GPU_TRACER_PIPELINE; kiosk && t <= GPU_TRACER_COMPUTE; t++) {
			struct render_options ot = o;
			ot.tracer = t;
			struct renderer rt;
			CHECK(renderer_plan_only(&rt, &g, &m, &cornell, &ot) == 0, "plan tracer %u", t);
			const char *names[2] = {"geometry staging", t == GPU_TRACER_COMPUTE ? "BVH staging" : "AS build scratch"};
			for (int k = 0; k < 2; k++) {
				const struct gpumem_res *x = find_res(&rt.gm, names[k]);
				CHECK(x && !x->frames && x->first <= GPUMEM_STEP_UPLOAD && x->last <= GPUMEM_STEP_TLAS,
				      "tracer %u: '%s' lives beyond the upload", t, names[k]);
			}
			renderer_destroy(&rt);
		}
		struct render_options os = o;
		os.split_lighting = true;
		renderer_destroy(&r);
		CHECK(renderer_plan_only(&r, &g, &m, &cornell, &os) == 0, "plan split");
		CHECK(find_res(&r.gm, "radiance indirect") != NULL, "split plans no indirect radiance");
		renderer_destroy(&r);
	}
	/* a kiosk's renderer refuses to read back, with a message, not a crash */
	struct render_options o = opts(32, 24);
	o.no_readback = true;
	struct renderer r;
	CHECK(renderer_create(&r, &g, &m, &cornell, &o) == 0, "create");
	CHECK(renderer_frame(&r, 0, 0) == 0, "frame");
	const uint8_t *ldr;
	CHECK(renderer_read(&r, &ldr, NULL) == FAUST_EXIT_USAGE, "read without readback buffers");
	renderer_destroy(&r);
}

/* Formats by need: the G-buffer's, the filter's, and what memreport says about them. */
TEST(gbuffer_formats)
{
	struct render_options o = opts(64, 48);
	o.mode = SVGF_MODE_SVGF;
	struct renderer r;
	CHECK(renderer_plan_only(&r, &g, &m, &cornell, &o) == 0, "plan");
	static const struct {
		const char *name;
		VkFormat format;
	} want[] = {
		{"G-buffer depth", VK_FORMAT_R32_SFLOAT},       {"G-buffer normal (kept)", VK_FORMAT_R16G16_SNORM},
		{"G-buffer id", VK_FORMAT_R16_UINT},            {"G-buffer depth gradient", VK_FORMAT_R16_SFLOAT},
		{"colour history", VK_FORMAT_R32G32B32A32_SFLOAT},
		{"moments history", VK_FORMAT_R32_SFLOAT},     {"moments (this frame)", VK_FORMAT_R32_SFLOAT},
		{"SVGF ping", VK_FORMAT_R32G32B32A32_SFLOAT},
	};
	for (size_t i = 0; i < ARRAY_SIZE(want); i++) {
		const struct gpumem_res *x = find_res(&r.gm, want[i].name);
		CHECK(x && x->format == want[i].format && x->why && strlen(x->why) > 10, "'%s': format %d, why %s",
		      want[i].name, x ? (int)x->format : -1, x && x->why ? x->why : "none");
	}
	CHECK(find_res(&r.gm, "colour history [1]") == NULL, "two colour histories");
	/* one frame's surface across frames: this frame's lives until the
	 * temporal pass copies it over the kept one */
	static const char *const surface[3] = {"G-buffer depth", "G-buffer normal", "G-buffer id"};
	for (int k = 0; k < 3; k++) {
		char kept[GPUMEM_NAME_MAX];
		snprintf(kept, sizeof(kept), "%s (kept)", surface[k]);
		const struct gpumem_res *n = find_res(&r.gm, surface[k]), *c = find_res(&r.gm, kept);
		CHECK(n && !n->frames && n->last == GPUMEM_STEP_TEMPORAL && c && c->frames && c->format == n->format,
		      "'%s': this frame's until the temporal pass, one kept across frames", surface[k]);
	}
	/* a decoded geometry copy for the a-trous taps on CPUs only (svgf_geo_copy),
	 * living from the variance pass to the a-trous passes; GPUs read the G-buffer */
	const struct gpumem_res *geo = find_res(&r.gm, "SVGF geometry copy");
	if (g.props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU)
		CHECK(geo && geo->format == VK_FORMAT_R32G32B32A32_SFLOAT && !geo->frames &&
			      geo->first == GPUMEM_STEP_VARIANCE && geo->last == GPUMEM_STEP_ATROUS,
		      "the CPU's geometry copy: rgba32f from the variance to the a-trous step");
	else
		CHECK(geo == NULL, "a decoded geometry image on a GPU");
	/* the history length rides in the colour history's alpha */
	CHECK(find_res(&r.gm, "history length [0]") == NULL, "a history length image");
	renderer_destroy(&r);
	/* the moments' mean is stored only where it is not the colour
	 * history's luminance: other alphas, or a filtered colour history */
	for (int k = 0; k < 2; k++) {
		struct render_options om = o;
		om.color_alpha = 0.2f;
		om.moments_alpha = k ? 0.2f : 0.3f;
		om.iterations = 5;
		om.history_tap = (uint32_t)k;
		CHECK(renderer_plan_only(&r, &g, &m, &cornell, &om) == 0, "plan");
		const struct gpumem_res *mh = find_res(&r.gm, "moments history"), *mn = find_res(&r.gm, "moments (this frame)");
		CHECK(mh && mn && mh->format == VK_FORMAT_R32G32_SFLOAT && mn->format == VK_FORMAT_R32G32_SFLOAT,
		      "%s: the moments hold the mean too (rg32f)", k ? "--history-tap 1" : "alphas 0.2, 0.3");
		renderer_destroy(&r);
	}
	o.svgf_geo = SVGF_GEO_GBUFFER;
	CHECK(renderer_plan_only(&r, &g, &m, &cornell, &o) == 0, "plan reading the G-buffer");
	CHECK(find_res(&r.gm, "SVGF geometry copy") == NULL, "a geometry copy with SVGF_GEO_GBUFFER");
	renderer_destroy(&r);
	o.svgf_geo = SVGF_GEO_AUTO;
	o.taa = TAA_ON;
	CHECK(renderer_plan_only(&r, &g, &m, &cornell, &o) == 0, "plan with TAA");
	const struct gpumem_res *th = find_res(&r.gm, "TAA history"), *tn = find_res(&r.gm, "TAA history (this frame)");
	CHECK(th && th->frames && tn && !tn->frames && tn->first == GPUMEM_STEP_TAA && tn->last == GPUMEM_STEP_TAA,
	      "one TAA history across frames, this frame's for the TAA step only");
	renderer_destroy(&r);
	/* traced with temporal gradients, the projection reads this frame's
	 * images before the tracer writes them: the last frame's, kept */
	o.gbuffer = GBUFFER_TRACE;
	o.temporal_gradients = true;
	CHECK(renderer_plan_only(&r, &g, &m, &cornell, &o) == 0, "plan with gradients");
	const struct gpumem_res *gd = find_res(&r.gm, "G-buffer depth"), *gg = find_res(&r.gm, "G-buffer depth gradient");
	CHECK(gd && gd->frames && gg && gg->frames, "traced, projected: this frame's surface across frames");
	renderer_destroy(&r);
	CHECK(gbuffer_id_format(32767) == VK_FORMAT_R16_UINT && gbuffer_id_format(32768) == VK_FORMAT_R32_UINT,
	      "id format at 32767/32768 instances: (32766 + 1) x 2 + 1 = 65535 is the largest 16-bit id");
}

/* The CPU's geometry copy is a speed trade: planned without a budget and
 * where the plan with it fits; left out (and the a-trous taps read the
 * G-buffer) where it does not, so the plan fits; the scaling plan makes
 * the same choice. An explicit choice (tests' svgf_geo) is not a trade. */
TEST(speed_trade_within_budget)
{
	if (g.props.deviceType != VK_PHYSICAL_DEVICE_TYPE_CPU) {
		printf("    (no geometry copy on this device: nothing to trade)\n");
		return;
	}
	const uint32_t w = 160, h = 120;
	struct render_options o = opts(w, h);
	o.mode = SVGF_MODE_SVGF;
	o.iterations = 2;
	o.no_readback = true;
	VkDeviceSize with = 0, without = 0;
	for (int k = 0; k < 2; k++) {
		o.svgf_geo = k ? SVGF_GEO_GBUFFER : SVGF_GEO_AUTO;
		struct renderer r;
		CHECK(renderer_plan_only(&r, &g, &m, &cornell, &o) == 0, "plan");
		const struct gpumem_res *geo = find_res(&r.gm, "SVGF geometry copy");
		CHECK(k || (geo && geo->trade && !geo->dropped), "no budget: the copy is planned, as a trade");
		struct memreport rep;
		memreport_collect(&rep, &m.permanent, &r.gm, &m, "plan", cornell.name, w, h, 0);
		*(k ? &without : &with) = rep.total.blocks;
		renderer_destroy(&r);
	}
	CHECK(with - without >= (VkDeviceSize)w * h * 16, "the copy adds %llu B", (unsigned long long)(with - without));
	const VkDeviceSize budgets[3] = {with, with - 1, without};
	o.svgf_geo = SVGF_GEO_AUTO;
	for (int k = 0; k < 3; k++) {
		o.device_budget = budgets[k];
		struct renderer r;
		CHECK(renderer_plan_only(&r, &g, &m, &cornell, &o) == 0, "plan");
		const struct gpumem_res *geo = find_res(&r.gm, "SVGF geometry copy");
		struct memreport rep;
		memreport_collect(&rep, &m.permanent, &r.gm, &m, "plan", cornell.name, w, h, o.device_budget);
		bool dropped = k > 0;
		CHECK(geo && geo->dropped == dropped && rep.dropped == (uint32_t)dropped, "budget %llu: copy dropped %d",
		      (unsigned long long)budgets[k], geo ? geo->dropped : -1);
		CHECK(rep.total.blocks == (dropped ? without : with) && !memreport_over(&rep), "budget %llu: plan %llu B",
		      (unsigned long long)budgets[k], (unsigned long long)rep.total.blocks);
		check_sharing(&r.gm, "dropped copy");
		/* the per-pixel figure from a plan with the same choice */
		CHECK(memreport_scale(&rep, &g, &m, &cornell, &o) == 0, "scale");
		double want = dropped ? 0.0 : 16.0;
		o.svgf_geo = SVGF_GEO_GBUFFER;
		struct memreport base;
		renderer_destroy(&r);
		CHECK(renderer_plan_only(&r, &g, &m, &cornell, &o) == 0, "plan");
		memreport_collect(&base, &m.permanent, &r.gm, &m, "plan", cornell.name, w, h, 0);
		CHECK(memreport_scale(&base, &g, &m, &cornell, &o) == 0, "scale");
		renderer_destroy(&r);
		o.svgf_geo = SVGF_GEO_AUTO;
		double d = rep.scaling.plan_per_pixel - base.scaling.plan_per_pixel;
		CHECK(fabs(d - want) < 0.5, "budget %llu: %.2f B/px over the G-buffer plan's, want %.0f",
		      (unsigned long long)budgets[k], d, want);
	}
	/* frames without the copy, validation (synchronization too) on */
	struct render_options small = o;
	small.width = 32;
	small.height = 24;
	small.device_budget = 1; /* only the copy is optional: the plan is refused, */
	struct renderer r;
	CHECK(renderer_create(&r, &g, &m, &cornell, &small) == FAUST_EXIT_MEMORY, "create over the budget");
	small.device_budget = 0;
	small.drop_optional = true; /* and made without it */
	o = small;
	CHECK(renderer_create(&r, &g, &m, &cornell, &o) == 0, "create within the budget");
	CHECK(!r.sv.o.geo_copy && r.sv.geo == r.sv.ch[0].ping[0], "the a-trous taps read the G-buffer");
	CHECK(renderer_frame(&r, 0, 0) == 0 && renderer_frame(&r, 0.05, 0) == 0, "frames");
	renderer_destroy(&r);
	/* an explicit copy is kept, and a plan over the budget refused */
	o.svgf_geo = SVGF_GEO_COPY;
	CHECK(renderer_plan_only(&r, &g, &m, &cornell, &o) == 0, "plan");
	const struct gpumem_res *geo = find_res(&r.gm, "SVGF geometry copy");
	CHECK(geo && !geo->trade && !geo->dropped, "SVGF_GEO_COPY is not a trade");
	renderer_destroy(&r);
}

/* Over budget: the plan says OVER and gpumem_allocate refuses, exit 5. */
TEST(over_budget_is_refused)
{
	struct render_options o = opts(160, 120);
	o.device_budget = 1u << 20; /* 160x120 needs 56 B/px = 1.03 MiB for the images and readbacks alone */
	struct renderer r;
	CHECK(renderer_plan_only(&r, &g, &m, &cornell, &o) == 0, "plan");
	struct memreport rep;
	memreport_collect(&rep, &m.permanent, &r.gm, &m, "plan", cornell.name, 160, 120, o.device_budget);
	renderer_destroy(&r);
	CHECK(memreport_over(&rep), "plan of %llu B not over 1 MiB", (unsigned long long)rep.total.blocks);
	int st = renderer_create(&r, &g, &m, &cornell, &o);
	CHECK(st == FAUST_EXIT_MEMORY, "renderer_create over budget returned %d", st);
	o.device_budget = rep.total.blocks; /* exactly the plan: fits */
	CHECK(renderer_plan_only(&r, &g, &m, &cornell, &o) == 0, "plan");
	memreport_collect(&rep, &m.permanent, &r.gm, &m, "plan", cornell.name, 160, 120, o.device_budget);
	renderer_destroy(&r);
	CHECK(!memreport_over(&rep), "a plan equal to its budget is over");
}

TEST(names_and_sizes_list)
{
	CHECK(strcmp(memreport_format_name(VK_FORMAT_R32G32B32A32_SFLOAT), "R32G32B32A32_SFLOAT") == 0, "format");
	CHECK(strcmp(memreport_format_name(VK_FORMAT_R8G8B8A8_UNORM), "R8G8B8A8_UNORM") == 0, "format");
	CHECK(strcmp(memreport_scope_name(VK_SYSTEM_ALLOCATION_SCOPE_INSTANCE), "instance") == 0, "scope");
	CHECK(strcmp(memreport_scope_name(VK_SYSTEM_ALLOCATION_SCOPE_COMMAND), "command") == 0, "scope");
	struct memreport_total t[4];
	uint32_t n = 0;
	CHECK(memreport_parse_sizes("640x360,1280x720,1920x1080", t, 4, &n) == 0 && n == 3, "n = %u", n);
	CHECK(t[2].width == 1920 && t[2].height == 1080, "third size %ux%u", t[2].width, t[2].height);
	CHECK(memreport_parse_sizes("640x360,", t, 4, &n) == 0 && n == 1, "trailing comma");
	CHECK(memreport_parse_sizes("640", t, 4, &n) == FAUST_EXIT_USAGE, "no x");
	CHECK(memreport_parse_sizes("0x10", t, 4, &n) == FAUST_EXIT_USAGE, "zero side");
	CHECK(memreport_parse_sizes("1x1,2x2,3x3,4x4,5x5", t, 4, &n) == FAUST_EXIT_USAGE, "too many");
	CHECK(memreport_parse_sizes("", t, 4, &n) == FAUST_EXIT_USAGE, "empty");
}

int
main(void)
{
	setenv("VK_DRIVER_FILES", "/usr/share/vulkan/icd.d/lvp_icd.json", 0);
	if (test_gpu_open(&m, 256, &g) != 0)
		return 1;
	scene_builtin_cornell(&m.permanent, &cornell);
	RUN(names_and_sizes_list);
	RUN(plan_scales_with_pixels);
	RUN(plan_scales_with_pixels_accumulating);
	RUN(plan_total_is_affine_in_pixels);
	RUN(plan_equals_actual);
	RUN(over_budget_is_refused);
	RUN(speed_trade_within_budget);
	RUN(shared_memory_is_never_live_twice);
	RUN(per_run_resources);
	RUN(gbuffer_formats);
	/* gpu_destroy reports any validation error: it fails the binary */
	return test_gpu_close(&m, &g, "test_memreport");
}
