/* memreport.c: the memory plan in numbers (see memreport.h). */
#include "memreport.h"

#include "err.h"
#include "json.h"
#include "outfile.h"

#include <errno.h>
#include <stdlib.h>
#include <math.h>
#include <string.h>

#define MIB (1024.0 * 1024.0)

/* >>names: each format with its bytes per texel */
#define MEMREPORT_FORMAT_LIST(X)              \
	X(R8_UNORM, 1)                        \
	X(R8G8_UNORM, 2)                      \
	X(R8G8B8A8_UNORM, 4)                  \
	X(R8G8B8A8_SRGB, 4)                   \
	X(B8G8R8A8_UNORM, 4)                  \
	X(B8G8R8A8_SRGB, 4)                   \
	X(A2B10G10R10_UNORM_PACK32, 4)        \
	X(B10G11R11_UFLOAT_PACK32, 4)         \
	X(R16_SFLOAT, 2)                      \
	X(R16_UINT, 2)                        \
	X(R16G16_SNORM, 4)                    \
	X(R16G16_SFLOAT, 4)                   \
	X(R16G16B16A16_SFLOAT, 8)             \
	X(R16G16B16A16_UNORM, 8)              \
	X(R32_SFLOAT, 4)                      \
	X(R32_UINT, 4)                        \
	X(R32G32_SFLOAT, 8)                   \
	X(R32G32_UINT, 8)                     \
	X(R32G32B32_SFLOAT, 12)               \
	X(R32G32B32A32_SFLOAT, 16)            \
	X(R32G32B32A32_UINT, 16)              \
	X(D16_UNORM, 2)                       \
	X(D32_SFLOAT, 4)

const char *
memreport_format_name(VkFormat f)
{
	switch (f) {
	case VK_FORMAT_UNDEFINED:
		return "-";
#define X(n, bytes)           \
	case VK_FORMAT_##n:   \
		return #n;
		MEMREPORT_FORMAT_LIST(X)
#undef X
	default:
		return "UNKNOWN_FORMAT";
	}
}

uint32_t
memreport_format_bytes(VkFormat f)
{
	switch (f) {
#define X(n, bytes)           \
	case VK_FORMAT_##n:   \
		return bytes;
		MEMREPORT_FORMAT_LIST(X)
#undef X
	default:
		return 0;
	}
}

VkDeviceSize
memreport_padding(bool is_image, VkFormat format, uint32_t width, uint32_t height, VkDeviceSize bytes)
{
	VkDeviceSize texels = (VkDeviceSize)memreport_format_bytes(format) * width * height;
	return is_image && texels && bytes > texels ? bytes - texels : 0;
}

const char *
memreport_scope_name(uint32_t scope)
{
	static const char *const names[HEAP_SCOPES] = {
		[VK_SYSTEM_ALLOCATION_SCOPE_COMMAND] = "command",
		[VK_SYSTEM_ALLOCATION_SCOPE_OBJECT] = "object",
		[VK_SYSTEM_ALLOCATION_SCOPE_CACHE] = "cache",
		[VK_SYSTEM_ALLOCATION_SCOPE_DEVICE] = "device",
		[VK_SYSTEM_ALLOCATION_SCOPE_INSTANCE] = "instance",
		[HEAP_SCOPE_OTHER] = "other (libpng)",
	};
	return scope < HEAP_SCOPES ? names[scope] : "?";
}

static void
flags_text(char *buf, size_t cap, VkMemoryPropertyFlags f)
{
	static const struct {
		VkMemoryPropertyFlags bit;
		const char *name;
	} bits[] = {
		{VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, "DEVICE_LOCAL"},
		{VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT, "HOST_VISIBLE"},
		{VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, "HOST_COHERENT"},
		{VK_MEMORY_PROPERTY_HOST_CACHED_BIT, "HOST_CACHED"},
		{VK_MEMORY_PROPERTY_LAZILY_ALLOCATED_BIT, "LAZILY_ALLOCATED"},
	};
	size_t at = 0;
	buf[0] = '\0';
	for (size_t i = 0; i < ARRAY_SIZE(bits); i++) {
		if (!(f & bits[i].bit))
			continue;
		int k = snprintf(buf + at, cap - at, "%s%s", at ? "|" : "", bits[i].name);
		if (k < 0 || (size_t)k >= cap - at)
			return;
		at += (size_t)k;
	}
	if (at == 0)
		snprintf(buf, cap, "none");
}

/* >>collect */
void
memreport_totals(const struct gpumem *m, uint32_t width, uint32_t height, struct memreport_total *t)
{
	memset(t, 0, sizeof(*t));
	t->width = width;
	t->height = height;
	for (uint32_t i = 0; i < m->block_count; i++) {
		t->blocks += m->blocks[i].size;
		t->peak += m->blocks[i].peak;
	}
	for (uint32_t i = 0; i < m->count; i++) {
		const struct gpumem_res *r = &m->res[i];
		if (r->dropped)
			continue; /* not in the plan */
		uint32_t p = r->pass < GPUMEM_PASS_COUNT ? r->pass : GPUMEM_PASS_UNIFORM;
		VkDeviceSize pad = memreport_padding(r->is_image, r->format, r->width, r->height, r->req.size);
		t->pass_bytes[p] += r->req.size;
		t->pass_padding[p] += pad;
		t->pass_count[p]++;
		t->used += r->req.size;
		t->padding += pad;
		t->resources++;
		for (uint32_t s = 0; s < GPUMEM_STEP_COUNT; s++)
			if (r->frames || (r->first <= s && s <= r->last)) {
				t->step_bytes[s] += r->req.size;
				t->step_padding[s] += pad;
			}
	}
	/* the padding the blocks hold: that of the step with the most bytes live */
	uint32_t busiest = 0;
	for (uint32_t s = 1; s < GPUMEM_STEP_COUNT; s++)
		if (t->step_bytes[s] > t->step_bytes[busiest])
			busiest = s;
	t->block_padding = t->step_padding[busiest] < t->blocks ? t->step_padding[busiest] : t->blocks;
}

static void
collect_heaps(struct memreport *rep, const struct gpu *g)
{
	VkPhysicalDeviceMemoryBudgetPropertiesEXT bp = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MEMORY_BUDGET_PROPERTIES_EXT};
	VkPhysicalDeviceMemoryProperties2 mp = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MEMORY_PROPERTIES_2};
	if (g->has_memory_budget)
		mp.pNext = &bp;
	vkGetPhysicalDeviceMemoryProperties2(g->phys, &mp);
	rep->heap_count = mp.memoryProperties.memoryHeapCount;
	for (uint32_t h = 0; h < rep->heap_count; h++) {
		struct memreport_heap *hp = &rep->heaps[h];
		hp->heap = h;
		hp->flags = mp.memoryProperties.memoryHeaps[h].flags;
		hp->size = mp.memoryProperties.memoryHeaps[h].size;
		hp->has_budget = g->has_memory_budget;
		if (hp->has_budget) {
			hp->budget = bp.heapBudget[h];
			hp->usage = bp.heapUsage[h];
		}
	}
}

void
memreport_collect(struct memreport *rep, arena *a, const struct gpumem *m, const struct mem *mem,
		  const char *source, const char *scene, uint32_t width, uint32_t height, VkDeviceSize budget)
{
	const struct gpu *g = m->g;
	memset(rep, 0, sizeof(*rep));
	rep->source = source;
	rep->scene = scene;
	snprintf(rep->device, sizeof(rep->device), "%s", g->props.deviceName);
	rep->width = width;
	rep->height = height;
	rep->budget = budget;
	collect_heaps(rep, g);
	for (uint32_t i = 0; i < m->block_count; i++) {
		const struct gpumem_block *b = &m->blocks[i];
		struct memreport_type *t = &rep->types[rep->type_count++];
		t->type = b->type;
		t->heap = g->mem_props.memoryTypes[b->type].heapIndex;
		t->flags = g->mem_props.memoryTypes[b->type].propertyFlags;
		t->blocks = 1;
		t->resources = b->resources;
		t->size = b->size;
		t->used = b->used;
		t->peak = b->peak;
		t->lost = b->size - b->peak;
		t->smallest = b->smallest;
		t->largest = b->largest;
		if (t->heap < rep->heap_count)
			rep->heaps[t->heap].planned += b->size;
	}
	rep->res_count = m->count;
	rep->res = arena_push(a, struct memreport_res, m->count ? m->count : 1);
	for (uint32_t i = 0; i < m->count; i++) {
		const struct gpumem_res *r = &m->res[i];
		struct memreport_res *o = &rep->res[i];
		memcpy(o->name, r->name, sizeof(o->name));
		o->pass = r->pass;
		o->is_image = r->is_image;
		o->format = r->format;
		o->width = r->width;
		o->height = r->height;
		o->bytes = r->req.size;
		o->alignment = r->req.alignment;
		o->offset = r->offset;
		o->type = r->type;
		o->frames = r->frames;
		o->first = r->first;
		o->last = r->last;
		o->shared = r->shared;
		o->why = r->why;
		o->trade = r->trade;
		o->dropped = r->dropped;
		rep->dropped += r->dropped;
	}
	memreport_totals(m, width, height, &rep->total);
	memreport_collect_host(rep, mem, 0);
}

void
memreport_collect_host(struct memreport *rep, const struct mem *mem, size_t frame_need)
{
	rep->host_plan = mem->plan;
	rep->host_fitted = mem->fitted;
	rep->reservation = mem->size;
	rep->capacity = mem_capacity(mem);
	mem_need(mem, frame_need, 0, &rep->need);
	rep->plan_size = mem_plan_size(&rep->need);
	rep->permanent_cap = mem->permanent.cap;
	rep->permanent_used = mem->permanent.pos;
	rep->permanent_peak = mem->permanent.peak;
	rep->frame_cap = mem->frame.cap;
	rep->frame_peak = mem->frame.peak;
	rep->driver = mem->driver.stats;
}

int
memreport_scale(struct memreport *rep, struct gpu *g, struct mem *m, const struct scene *s,
		const struct render_options *o)
{
	struct memreport_total big = {0};
	struct render_options o2 = *o;
	o2.width = 2 * o->width;
	o2.height = 2 * o->height;
	/* the same choice of speed trades as this plan's, whatever the budget says at 2W x 2H */
	o2.device_budget = 0;
	o2.drop_optional = rep->dropped > 0;
	arena_temp tmp = arena_temp_begin(&m->permanent);
	struct renderer r;
	int st = renderer_plan_only(&r, g, m, s, &o2);
	if (st == 0)
		memreport_totals(&r.gm, o2.width, o2.height, &big);
	renderer_destroy(&r);
	arena_temp_end(tmp);
	TRY(st);
	const struct memreport_total *t = &rep->total;
	double px = (double)o->width * o->height, dpx = 3.0 * px;
	struct memreport_scaling *sc = &rep->scaling;
	/* from the texels: the driver's padding (NVIDIA's) is not affine in
	 * the pixels, so it is taken out of both plans and reported apart */
#define TEXELS(f, pad) ((double)(big.f - big.pad) - (double)(t->f - t->pad))
	sc->plan_per_pixel = TEXELS(blocks, block_padding) / dpx;
	sc->fixed = (double)(t->blocks - t->block_padding) - px * sc->plan_per_pixel;
	sc->sum_per_pixel = TEXELS(used, padding) / dpx;
	for (uint32_t p = 0; p < GPUMEM_PASS_COUNT; p++)
		sc->pass_per_pixel[p] = TEXELS(pass_bytes[p], pass_padding[p]) / dpx;
	for (uint32_t k = 0; k < GPUMEM_STEP_COUNT; k++)
		sc->step_per_pixel[k] = TEXELS(step_bytes[k], step_padding[k]) / dpx;
#undef TEXELS
	sc->padding = (double)t->padding;
	sc->block_padding = (double)t->block_padding;
	rep->has_scaling = true;
	return 0;
}

/* "frames" (lives across frames) or "first..last" step, into buf */
static const char *
life_text(char *buf, size_t cap, const struct memreport_res *r)
{
	if (r->dropped)
		snprintf(buf, cap, "not planned");
	else if (r->frames)
		snprintf(buf, cap, "frames");
	else if (r->first == r->last)
		snprintf(buf, cap, "%s", gpumem_step_name(r->first));
	else
		snprintf(buf, cap, "%s..%s", gpumem_step_name(r->first), gpumem_step_name(r->last));
	return buf;
}

/* Do resources a and b of the report occupy common bytes of one block? */
static bool
same_memory(const struct memreport_res *a, const struct memreport_res *b)
{
	return a != b && !a->dropped && !b->dropped && a->type == b->type && a->offset < b->offset + b->bytes &&
	       b->offset < a->offset + a->bytes;
}

bool
memreport_over(const struct memreport *rep)
{
	return rep->budget && rep->total.blocks > rep->budget;
}

/* >>text */
static void
print_bytes(FILE *out, const char *label, VkDeviceSize b)
{
	fprintf(out, "  %-22s %14llu B  %10.2f MiB\n", label, (unsigned long long)b, (double)b / MIB);
}

static void
print_budget(FILE *out, VkDeviceSize total, VkDeviceSize budget)
{
	if (!budget) {
		fprintf(out, "budget: none (--budget-mib N sets one)\n");
		return;
	}
	if (total > budget)
		fprintf(out, "budget: %.2f MiB: OVER by %llu B (%.2f MiB)\n", (double)budget / MIB,
			(unsigned long long)(total - budget), (double)(total - budget) / MIB);
	else
		fprintf(out, "budget: %.2f MiB: OK, %llu B (%.2f MiB) left\n", (double)budget / MIB,
			(unsigned long long)(budget - total), (double)(budget - total) / MIB);
}

/* memreport_print: memory types and heaps */
static void
print_types(FILE *out, const struct memreport *rep)
{
	fprintf(out, "\ndevice memory by type (one block per type)\n");
	fprintf(out, "  %-4s %-4s %-52s %6s %9s %12s %12s %12s %10s %10s %12s\n", "type", "heap", "flags", "blocks",
		"resources", "block B", "sum B", "peak B", "lost B", "smallest", "largest");
	for (uint32_t i = 0; i < rep->type_count; i++) {
		const struct memreport_type *t = &rep->types[i];
		char fl[128];
		flags_text(fl, sizeof(fl), t->flags);
		fprintf(out, "  %-4u %-4u %-52s %6u %9u %12llu %12llu %12llu %10llu %10llu %12llu\n", t->type, t->heap, fl,
			t->blocks, t->resources, (unsigned long long)t->size, (unsigned long long)t->used,
			(unsigned long long)t->peak, (unsigned long long)t->lost, (unsigned long long)t->smallest,
			(unsigned long long)t->largest);
	}

	fprintf(out, "\nheaps\n");
	for (uint32_t h = 0; h < rep->heap_count; h++) {
		const struct memreport_heap *hp = &rep->heaps[h];
		fprintf(out, "  heap %u%s: size %.2f MiB, this plan %.2f MiB", h,
			(hp->flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) ? " (device local)" : "",
			(double)hp->size / MIB, (double)hp->planned / MIB);
		if (hp->has_budget)
			fprintf(out, ", driver budget %.2f MiB, in use %.2f MiB (VK_EXT_memory_budget)\n",
				(double)hp->budget / MIB, (double)hp->usage / MIB);
		else
			fprintf(out, ", no budget reported (no VK_EXT_memory_budget)\n");
	}
}

/* memreport_print: the resource table, by pass */
static void
print_resources(FILE *out, const struct memreport *rep)
{
	fprintf(out, "\nresources (life: the steps of a frame it holds data in, or frames: across frames; "
		     "shares: the resources at the same bytes)\n");
	fprintf(out, "  %3s %-32s %-24s %-22s %11s %12s %12s %4s %-22s %-14s %s\n", "#", "name", "pass", "format",
		"extent", "bytes", "offset", "type", "life", "shares", "format chosen because");
	for (uint32_t p = 0; p < GPUMEM_PASS_COUNT; p++) {
		for (uint32_t i = 0; i < rep->res_count; i++) {
			const struct memreport_res *r = &rep->res[i];
			if (r->pass != p)
				continue;
			char ext[32], life[48], shares[64] = "-";
			if (r->is_image)
				snprintf(ext, sizeof(ext), "%ux%u", r->width, r->height);
			else
				snprintf(ext, sizeof(ext), "buffer");
			size_t at = 0;
			for (uint32_t k = 0; k < rep->res_count && at + 8 < sizeof(shares); k++)
				if (same_memory(r, &rep->res[k]))
					at += (size_t)snprintf(shares + at, sizeof(shares) - at, "%s#%u", at ? "," : "", k);
			char offset[24] = "-";
			if (!r->dropped)
				snprintf(offset, sizeof(offset), "%llu", (unsigned long long)r->offset);
			fprintf(out, "  %3u %-32s %-24s %-22s %11s %12llu %12s %4u %-22s %-14s %s%s%s\n", i, r->name,
				gpumem_pass_name(r->pass), r->is_image ? memreport_format_name(r->format) : "-", ext,
				(unsigned long long)r->bytes, offset, r->type, life_text(life, sizeof(life), r), shares,
				r->why ? r->why : "-", r->trade ? "; a speed trade: " : "", r->trade ? r->trade : "");
		}
	}
}

/* memreport_print: bytes by pass, the totals and the per-pixel scaling */
static void
print_totals(FILE *out, const struct memreport *rep)
{
	const struct memreport_total *t = &rep->total;
	fprintf(out, "\nby pass\n");
	for (uint32_t p = 0; p < GPUMEM_PASS_COUNT; p++) {
		if (!t->pass_count[p])
			continue;
		fprintf(out, "  %-24s %3u resources %12llu B %10.2f MiB %5.1f%%\n", gpumem_pass_name(p),
			t->pass_count[p], (unsigned long long)t->pass_bytes[p], (double)t->pass_bytes[p] / MIB,
			t->used ? 100.0 * (double)t->pass_bytes[p] / (double)t->used : 0.0);
	}

	fprintf(out, "\ntotals\n");
	fprintf(out, "  %-22s %14u\n", "resources", t->resources);
	fprintf(out, "  %-22s %14u\n", "blocks", rep->type_count);
	print_bytes(out, "sum of sizes", t->used);
	print_bytes(out, "plan peak", t->peak);
	print_bytes(out, "bytes in blocks", t->blocks);
	print_bytes(out, "saved by sharing", t->used > t->blocks ? t->used - t->blocks : 0);
	print_bytes(out, "alignment, packing", t->blocks - t->peak);
	fprintf(out, "  (plan peak: the most bytes live in one step of a frame; bytes in blocks: what is allocated)\n");
	for (uint32_t i = 0; i < rep->res_count; i++)
		if (rep->res[i].trade)
			fprintf(out, "  speed trade %-22s %s (%llu B)\n", rep->res[i].name,
				rep->res[i].dropped ? "not planned: the plan with it is over the budget" : "planned",
				(unsigned long long)rep->res[i].bytes);
	if (rep->has_scaling) {
		const struct memreport_scaling *sc = &rep->scaling;
		fprintf(out, "\nper pixel (this plan and one at %ux%u: blocks = fixed + pixels x plan B/px)\n",
			2 * rep->width, 2 * rep->height);
		fprintf(out, "  %-24s %10.2f B/px\n", "plan (sharing included)", sc->plan_per_pixel);
		fprintf(out, "  %-24s %10.2f MiB\n", "fixed part", sc->fixed / MIB);
		fprintf(out, "  %-24s %10.2f MiB (images' bytes over their texels, here; %.2f MiB of it in the blocks; "
			     "not in the figures above)\n", "driver's image padding", sc->padding / MIB,
			sc->block_padding / MIB);
		fprintf(out, "  %-24s %10.2f B/px\n", "sum of sizes", sc->sum_per_pixel);
		for (uint32_t p = 0; p < GPUMEM_PASS_COUNT; p++)
			if (sc->pass_per_pixel[p] != 0.0)
				fprintf(out, "    %-22s %10.2f B/px\n", gpumem_pass_name(p), sc->pass_per_pixel[p]);
		fprintf(out, "  %-24s (the plan B/px is the largest)\n", "live in each step");
		for (uint32_t s = 0; s < GPUMEM_STEP_COUNT; s++)
			fprintf(out, "    %-22s %10.2f B/px\n", gpumem_step_name(s), sc->step_per_pixel[s]);
	}
}

/* memreport_print: the host reservation and its parts */
static void
print_host(FILE *out, const struct memreport *rep)
{
	const struct mem_plan *n = &rep->need;
	if (!rep->host_plan)
		fprintf(out, "\nhost memory (one reservation of %.2f MiB, --arena-mib)\n", (double)rep->reservation / MIB);
	else
		fprintf(out, "\nhost memory (--arena-mib plan: %.2f MiB of address space at start, %s)\n",
			(double)rep->reservation / MIB,
			rep->host_fitted ? "fitted to the plan after set-up" : "not fitted: a plan, or a sweep of plans");
	fprintf(out, "  arena from the plan     %.2f MiB (--arena-mib plan): each part's need + %d%% + %d MiB\n",
		(double)rep->plan_size / MIB, MEM_MARGIN_PCT, MEM_FLOOR_MIB);
	fprintf(out, "    permanent arena      need %12zu B (peak), size %12zu B\n", n->permanent,
		mem_part_size(n->permanent));
	fprintf(out, "    frame arena          need %12zu B (a frame's scratch), size %12zu B\n", n->frame,
		mem_part_size(n->frame));
	fprintf(out, "    driver heap          need %12zu B (peak), size %12zu B\n", n->driver, mem_part_size(n->driver));
	fprintf(out, "  capacity now           %.2f MiB\n", (double)rep->capacity / MIB);
	fprintf(out, "  permanent arena        capacity %12zu B, used %12zu B (%.2f MiB)\n", rep->permanent_cap,
		rep->permanent_used, (double)rep->permanent_used / MIB);
	fprintf(out, "  frame arena            capacity %12zu B, peak %12zu B\n", rep->frame_cap, rep->frame_peak);
	const struct heap_stats *d = &rep->driver;
	fprintf(out, "  driver heap            capacity %12zu B, current %zu B, peak %zu B, live %zu, failures %llu\n",
		d->capacity, d->current, d->peak, d->live, (unsigned long long)d->failures);
	fprintf(out, "    %-18s %12s %12s %10s\n", "scope", "current B", "peak B", "allocs");
	for (uint32_t s = 0; s < HEAP_SCOPES; s++)
		fprintf(out, "    %-18s %12zu %12zu %10llu\n", memreport_scope_name(s), d->scope_current[s],
			d->scope_peak[s], (unsigned long long)d->scope_allocs[s]);
	fprintf(out, "  --arena-mib N for these peaks %zu MiB: each part's over its share, + %d%% (%s)\n",
		mem_mib_for(rep->permanent_peak, rep->frame_peak, d->peak), MEM_MARGIN_PCT,
		strcmp(rep->source, "plan") == 0 ? "a plan's: faust render --memory-report measures a run"
						 : "this run's");
}

void
memreport_print(FILE *out, const struct memreport *rep)
{
	fprintf(out, "memory report: scene %s, %ux%u, %s, device %s\n", rep->scene, rep->width, rep->height,
		strcmp(rep->source, "plan") == 0 ? "plan (no device memory allocated)"
						 : "allocated (measured after rendering)",
		rep->device);

	print_types(out, rep);
	print_resources(out, rep);
	print_totals(out, rep);
	print_host(out, rep);
	fprintf(out, "\n");
	print_budget(out, rep->total.blocks, rep->budget);
}

/* Index of the largest (by pixels) total that fits; -1 if none does. */
static int
largest_fitting(const struct memreport_total *s, uint32_t n, VkDeviceSize budget)
{
	int best = -1;
	for (uint32_t i = 0; i < n; i++) {
		if (budget && s[i].blocks > budget)
			continue;
		if (best < 0 || (uint64_t)s[i].width * s[i].height >
					(uint64_t)s[best].width * s[best].height)
			best = (int)i;
	}
	return best;
}

void
memreport_print_sizes(FILE *out, const struct memreport_total *s, uint32_t n, VkDeviceSize budget)
{
	fprintf(out, "\ntotals by resolution\n");
	fprintf(out, "  %-11s", "size");
	for (uint32_t p = 0; p < GPUMEM_PASS_COUNT; p++)
		if (s[0].pass_count[p])
			fprintf(out, " %12.12s", gpumem_pass_name(p));
	fprintf(out, " %14s %10s %s\n", "total B", "MiB", "budget");
	for (uint32_t i = 0; i < n; i++) {
		char sz[32];
		snprintf(sz, sizeof(sz), "%ux%u", s[i].width, s[i].height);
		fprintf(out, "  %-11s", sz);
		for (uint32_t p = 0; p < GPUMEM_PASS_COUNT; p++)
			if (s[0].pass_count[p])
				fprintf(out, " %12llu", (unsigned long long)s[i].pass_bytes[p]);
		const char *verdict = !budget ? "-" : s[i].blocks > budget ? "OVER" : "OK";
		fprintf(out, " %14llu %10.2f %s\n", (unsigned long long)s[i].blocks, (double)s[i].blocks / MIB,
			verdict);
	}
	int best = largest_fitting(s, n, budget);
	if (best < 0)
		fprintf(out, "largest size that fits: none of the listed sizes fits %.2f MiB\n", (double)budget / MIB);
	else
		fprintf(out, "largest size that fits%s: %ux%u (%.2f MiB)\n", budget ? " the budget" : " (no budget)",
			s[best].width, s[best].height, (double)s[best].blocks / MIB);
}

/* >>json: one function per section, all through json.h */
static void
json_total(struct json_writer *w, const struct memreport_total *t, VkDeviceSize budget)
{
	json_object(w, 0);
	json_kv_uint(w, "width", t->width);
	json_kv_uint(w, "height", t->height);
	json_kv_uint(w, "blocks_bytes", t->blocks);
	json_kv_uint(w, "used_bytes", t->used);
	json_kv_uint(w, "resources", t->resources);
	json_kv_bool(w, "fits", !budget || t->blocks <= budget);
	json_key(w, "passes");
	json_object(w, 0);
	for (uint32_t p = 0; p < GPUMEM_PASS_COUNT; p++)
		if (t->pass_count[p])
			json_kv_uint(w, gpumem_pass_name(p), t->pass_bytes[p]);
	json_end(w);
	json_end(w);
}

static void
json_types(struct json_writer *w, const struct memreport *rep)
{
	json_key(w, "memory_types");
	json_array(w, JSON_LINES);
	for (uint32_t i = 0; i < rep->type_count; i++) {
		const struct memreport_type *t = &rep->types[i];
		char fl[128];
		flags_text(fl, sizeof(fl), t->flags);
		json_object(w, 0);
		json_kv_uint(w, "type", t->type);
		json_kv_uint(w, "heap", t->heap);
		json_kv_string(w, "flags", fl);
		json_kv_uint(w, "blocks", t->blocks);
		json_kv_uint(w, "allocations", t->resources);
		json_kv_uint(w, "block_bytes", t->size);
		json_kv_uint(w, "used_bytes", t->used);
		json_kv_uint(w, "peak_bytes", t->peak);
		json_kv_uint(w, "alignment_bytes", t->lost);
		json_kv_uint(w, "smallest", t->smallest);
		json_kv_uint(w, "largest", t->largest);
		json_end(w);
	}
	json_end(w);
	json_key(w, "heaps");
	json_array(w, JSON_LINES);
	for (uint32_t h = 0; h < rep->heap_count; h++) {
		const struct memreport_heap *hp = &rep->heaps[h];
		json_object(w, 0);
		json_kv_uint(w, "heap", h);
		json_kv_bool(w, "device_local", (hp->flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) != 0);
		json_kv_uint(w, "size", hp->size);
		json_kv_uint(w, "planned", hp->planned);
		json_key(w, "budget");
		hp->has_budget ? json_uint(w, hp->budget) : json_null(w);
		json_key(w, "usage");
		hp->has_budget ? json_uint(w, hp->usage) : json_null(w);
		json_end(w);
	}
	json_end(w);
}

static void
json_resources(struct json_writer *w, const struct memreport *rep)
{
	json_key(w, "resources");
	json_array(w, JSON_LINES);
	for (uint32_t i = 0; i < rep->res_count; i++) {
		const struct memreport_res *r = &rep->res[i];
		json_object(w, 0);
		json_kv_string(w, "name", r->name);
		json_kv_string(w, "pass", gpumem_pass_name(r->pass));
		json_kv_string(w, "kind", r->is_image ? "image" : "buffer");
		json_key(w, "format");
		r->is_image ? json_string(w, memreport_format_name(r->format)) : json_null(w);
		json_kv_uint(w, "width", r->width);
		json_kv_uint(w, "height", r->height);
		json_kv_uint(w, "bytes", r->bytes);
		json_kv_uint(w, "alignment", r->alignment);
		json_kv_uint(w, "offset", r->offset);
		json_kv_uint(w, "type", r->type);
		json_kv_bool(w, "across_frames", r->frames);
		json_key(w, "first_step");
		r->frames ? json_null(w) : json_string(w, gpumem_step_name(r->first));
		json_key(w, "last_step");
		r->frames ? json_null(w) : json_string(w, gpumem_step_name(r->last));
		json_key(w, "shares_with");
		json_array(w, 0);
		for (uint32_t k = 0; k < rep->res_count; k++)
			if (same_memory(r, &rep->res[k]))
				json_string(w, rep->res[k].name);
		json_end(w);
		json_key(w, "format_why");
		r->why ? json_string(w, r->why) : json_null(w);
		json_key(w, "speed_trade");
		r->trade ? json_string(w, r->trade) : json_null(w);
		json_kv_bool(w, "planned", !r->dropped);
		json_end(w);
	}
	json_end(w);
	json_key(w, "passes");
	json_array(w, JSON_LINES);
	for (uint32_t p = 0; p < GPUMEM_PASS_COUNT; p++) {
		if (!rep->total.pass_count[p])
			continue;
		json_object(w, 0);
		json_kv_string(w, "pass", gpumem_pass_name(p));
		json_kv_uint(w, "resources", rep->total.pass_count[p]);
		json_kv_uint(w, "bytes", rep->total.pass_bytes[p]);
		json_end(w);
	}
	json_end(w);
	const struct memreport_total *t = &rep->total;
	json_key(w, "totals");
	json_object(w, 0);
	json_kv_uint(w, "resources", t->resources);
	json_kv_uint(w, "blocks", rep->type_count);
	json_kv_uint(w, "block_bytes", t->blocks);
	json_kv_uint(w, "used_bytes", t->used);
	json_kv_uint(w, "peak_bytes", t->peak);
	json_kv_uint(w, "alignment_bytes", t->blocks - t->peak);
	json_end(w);
	if (!rep->has_scaling)
		return;
	const struct memreport_scaling *sc = &rep->scaling;
	json_key(w, "per_pixel");
	json_object(w, 0);
	json_kv_double(w, "plan_bytes_per_pixel", sc->plan_per_pixel, "%.3f");
	json_kv_double(w, "fixed_bytes", sc->fixed, "%.0f");
	json_kv_double(w, "padding_bytes", sc->padding, "%.0f");
	json_kv_double(w, "block_padding_bytes", sc->block_padding, "%.0f");
	json_kv_double(w, "sum_bytes_per_pixel", sc->sum_per_pixel, "%.3f");
	json_key(w, "passes");
	json_object(w, 0);
	for (uint32_t p = 0; p < GPUMEM_PASS_COUNT; p++)
		if (sc->pass_per_pixel[p] != 0.0)
			json_kv_double(w, gpumem_pass_name(p), sc->pass_per_pixel[p], "%.3f");
	json_end(w);
	json_key(w, "steps"); /* bytes per pixel live in each step */
	json_object(w, 0);
	for (uint32_t s = 0; s < GPUMEM_STEP_COUNT; s++)
		json_kv_double(w, gpumem_step_name(s), sc->step_per_pixel[s], "%.3f");
	json_end(w);
	json_end(w);
}

static void
json_host(struct json_writer *w, const struct memreport *rep)
{
	const struct heap_stats *d = &rep->driver;
	json_key(w, "host");
	json_object(w, 0);
	json_kv_string(w, "arena_mib", rep->host_plan ? "plan" : "fixed");
	json_kv_bool(w, "fitted", rep->host_fitted);
	json_kv_uint(w, "reservation", rep->reservation);
	json_kv_uint(w, "capacity", rep->capacity);
	json_kv_uint(w, "plan_bytes", rep->plan_size);
	json_kv_uint(w, "plan_mib", (rep->plan_size + (1u << 20) - 1) >> 20);
	json_kv_uint(w, "margin_pct", MEM_MARGIN_PCT);
	json_kv_uint(w, "floor_mib", MEM_FLOOR_MIB);
	json_key(w, "need");
	json_object(w, 0);
	json_kv_uint(w, "permanent", rep->need.permanent);
	json_kv_uint(w, "frame", rep->need.frame);
	json_kv_uint(w, "driver_heap", rep->need.driver);
	json_end(w);
	json_kv_uint(w, "arena_mib_needed", mem_mib_for(rep->permanent_peak, rep->frame_peak, rep->driver.peak));
	json_key(w, "permanent");
	json_object(w, 0);
	json_kv_uint(w, "capacity", rep->permanent_cap);
	json_kv_uint(w, "used", rep->permanent_used);
	json_kv_uint(w, "peak", rep->permanent_peak);
	json_end(w);
	json_key(w, "frame");
	json_object(w, 0);
	json_kv_uint(w, "capacity", rep->frame_cap);
	json_kv_uint(w, "peak", rep->frame_peak);
	json_end(w);
	json_key(w, "driver_heap");
	json_object(w, 0);
	json_kv_uint(w, "capacity", d->capacity);
	json_kv_uint(w, "current", d->current);
	json_kv_uint(w, "peak", d->peak);
	json_kv_uint(w, "live", d->live);
	json_kv_uint(w, "allocs", d->allocs);
	json_kv_uint(w, "frees", d->frees);
	json_kv_uint(w, "failures", d->failures);
	json_key(w, "scopes");
	json_array(w, JSON_LINES);
	for (uint32_t s = 0; s < HEAP_SCOPES; s++) {
		json_object(w, 0);
		json_kv_string(w, "scope", memreport_scope_name(s));
		json_kv_uint(w, "current", d->scope_current[s]);
		json_kv_uint(w, "peak", d->scope_peak[s]);
		json_kv_uint(w, "allocs", d->scope_allocs[s]);
		json_end(w);
	}
	json_end(w);
	json_end(w);
	json_end(w);
}

static void
json_budget(struct json_writer *w, const struct memreport *rep, const struct memreport_total *sizes, uint32_t n)
{
	const struct memreport_total *t = &rep->total;
	json_key(w, "budget");
	json_object(w, 0);
	if (rep->budget) {
		bool over = memreport_over(rep);
		json_kv_uint(w, "bytes", rep->budget);
		json_kv_string(w, "status", over ? "OVER" : "OK");
		json_kv_uint(w, over ? "over_by" : "left", over ? t->blocks - rep->budget : rep->budget - t->blocks);
	} else {
		json_key(w, "bytes");
		json_null(w);
		json_kv_string(w, "status", "none");
	}
	json_end(w);
	if (!n)
		return;
	json_key(w, "sizes");
	json_array(w, JSON_LINES);
	for (uint32_t i = 0; i < n; i++)
		json_total(w, &sizes[i], rep->budget);
	json_end(w);
	int best = largest_fitting(sizes, n, rep->budget);
	json_key(w, "largest_fitting");
	if (best < 0) {
		json_null(w);
	} else {
		char wh[32];
		snprintf(wh, sizeof(wh), "%ux%u", sizes[best].width, sizes[best].height);
		json_string(w, wh);
	}
}

void
memreport_print_json(FILE *out, const struct memreport *rep, const struct memreport_total *sizes, uint32_t n)
{
	struct json_writer w;
	json_init(&w, out);
	json_object(&w, JSON_LINES);
	json_kv_string(&w, "source", rep->source);
	json_kv_string(&w, "scene", rep->scene);
	json_kv_string(&w, "device", rep->device);
	json_kv_uint(&w, "width", rep->width);
	json_kv_uint(&w, "height", rep->height);
	json_types(&w, rep);
	json_resources(&w, rep);
	json_host(&w, rep);
	json_budget(&w, rep, sizes, n);
	json_finish(&w);
}

/* >>svg */
static const char *const pass_colors[GPUMEM_PASS_COUNT + 1] = {
	"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948",
	"#b07aa1", "#ff9da7", "#9c755f", "#bab0ac", "#86bcb6", "#8cd17d", "#d3d3d3", /* last: alignment */
};
_Static_assert(GPUMEM_PASS_COUNT + 1 <= 13, "one colour per pass, plus alignment");

static void
xml_text(FILE *out, const char *s)
{
	for (; *s; s++) {
		if (*s == '&')
			fputs("&amp;", out);
		else if (*s == '<')
			fputs("&lt;", out);
		else if (*s == '>')
			fputs("&gt;", out);
		else if (*s == '"')
			fputs("&quot;", out);
		else
			fputc(*s, out);
	}
}

int
memreport_write_svg(const char *path, const struct memreport_total *t, uint32_t n, VkDeviceSize budget)
{
	struct outfile of;
	TRY(outfile_open(&of, path));
	FILE *f = of.fp;
	const double left = 110, bar_w = 560, bar_h = 26, gap = 12, top = 40;
	VkDeviceSize maxb = budget;
	for (uint32_t i = 0; i < n; i++)
		if (t[i].blocks > maxb)
			maxb = t[i].blocks;
	if (maxb == 0)
		maxb = 1;
	const double scale = bar_w / (double)maxb;
	double legend_y = top + n * (bar_h + gap) + 20;
	uint32_t legend_rows = (GPUMEM_PASS_COUNT + 1 + 2) / 3;
	double height = legend_y + legend_rows * 20 + 20;
	double width = left + bar_w + 130;
	fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
	fprintf(f, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
		   "viewBox=\"0 0 %.0f %.0f\" font-family=\"sans-serif\" font-size=\"12\">\n",
		width, height, width, height);
	fprintf(f, "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n");
	fprintf(f, "<text x=\"%.0f\" y=\"22\" font-size=\"15\" font-weight=\"bold\">faust device memory plan: "
		   "bytes per pass</text>\n", left);
	for (uint32_t i = 0; i < n; i++) {
		double y = top + i * (bar_h + gap);
		fprintf(f, "<g>\n<text x=\"%.0f\" y=\"%.1f\" text-anchor=\"end\">%ux%u</text>\n", left - 8,
			y + bar_h * 0.65, t[i].width, t[i].height);
		double x = left;
		for (uint32_t p = 0; p <= GPUMEM_PASS_COUNT; p++) {
			VkDeviceSize b = p < GPUMEM_PASS_COUNT ? t[i].pass_bytes[p] : t[i].blocks - t[i].used;
			if (!b)
				continue;
			double w = (double)b * scale;
			fprintf(f, "<rect x=\"%.2f\" y=\"%.1f\" width=\"%.2f\" height=\"%.0f\" fill=\"%s\"><title>",
				x, y, w, bar_h, pass_colors[p]);
			xml_text(f, p < GPUMEM_PASS_COUNT ? gpumem_pass_name(p) : "alignment");
			fprintf(f, ": %llu B</title></rect>\n", (unsigned long long)b);
			x += w;
		}
		fprintf(f, "<text x=\"%.2f\" y=\"%.1f\">%.2f MiB</text>\n</g>\n", x + 6, y + bar_h * 0.65,
			(double)t[i].blocks / MIB);
	}
	if (budget) {
		double bx = left + (double)budget * scale;
		fprintf(f, "<line x1=\"%.2f\" y1=\"%.0f\" x2=\"%.2f\" y2=\"%.1f\" stroke=\"black\" "
			   "stroke-dasharray=\"4 3\"/>\n", bx, top - 6, bx, legend_y - 14);
		fprintf(f, "<text x=\"%.2f\" y=\"%.0f\" text-anchor=\"middle\">budget %.2f MiB</text>\n", bx, top - 8,
			(double)budget / MIB);
	}
	for (uint32_t p = 0; p <= GPUMEM_PASS_COUNT; p++) {
		double lx = left + (double)(p % 3) * 200.0, ly = legend_y + floor(p / 3.0) * 20.0; /* 3 per row */
		fprintf(f, "<rect x=\"%.0f\" y=\"%.0f\" width=\"12\" height=\"12\" fill=\"%s\"/>", lx, ly,
			pass_colors[p]);
		fprintf(f, "<text x=\"%.0f\" y=\"%.0f\">", lx + 18, ly + 10);
		xml_text(f, p < GPUMEM_PASS_COUNT ? gpumem_pass_name(p) : "alignment");
		fprintf(f, "</text>\n");
	}
	fprintf(f, "</svg>\n");
	return outfile_commit(&of);
}

/* >>command */
int
memreport_parse_sizes(const char *list, struct memreport_total *out, uint32_t cap, uint32_t *n)
{
	*n = 0;
	const char *p = list;
	while (*p) {
		char *end;
		errno = 0;
		unsigned long w = strtoul(p, &end, 10);
		if (end == p || *end != 'x')
			return err_fail(FAUST_EXIT_USAGE, "--sizes %s: expected WxH,WxH,... (see faust --help)", list);
		p = end + 1;
		unsigned long h = strtoul(p, &end, 10);
		if (end == p || (*end != ',' && *end != '\0') || errno || w < 1 || h < 1 || w > 16384 || h > 16384)
			return err_fail(FAUST_EXIT_USAGE, "--sizes %s: expected WxH,WxH,... with sides in 1..16384",
					list);
		if (*n == cap)
			return err_fail(FAUST_EXIT_USAGE, "--sizes: at most %u sizes", cap);
		memset(&out[*n], 0, sizeof(out[*n]));
		out[*n].width = (uint32_t)w;
		out[*n].height = (uint32_t)h;
		(*n)++;
		p = *end == ',' ? end + 1 : end;
	}
	if (*n == 0)
		return err_fail(FAUST_EXIT_USAGE, "--sizes: no sizes given");
	return 0;
}

static int
over_message(const struct memreport *rep)
{
	return err_fail(FAUST_EXIT_MEMORY, "memory plan at %ux%u needs %.2f MiB, OVER the budget of %.2f MiB by %.2f MiB",
			rep->width, rep->height, (double)rep->total.blocks / MIB, (double)rep->budget / MIB,
			(double)(rep->total.blocks - rep->budget) / MIB);
}

int
memreport_command(struct gpu *g, struct mem *m, const struct scene *s, const struct render_options *o,
		  const struct memreport_options *mo)
{
	struct memreport_total sizes[MEMREPORT_MAX_SIZES] = {0};
	uint32_t n = 0;
	if (mo->sizes)
		TRY(memreport_parse_sizes(mo->sizes, sizes, MEMREPORT_MAX_SIZES, &n));
	struct renderer r;
	TRY(renderer_plan_only(&r, g, m, s, o));
	struct memreport rep;
	memreport_collect(&rep, &m->permanent, &r.gm, m, "plan", s->name, o->width, o->height, o->device_budget);
	memreport_collect_host(&rep, m, renderer_frame_scratch(&r));
	renderer_destroy(&r);
	TRY(memreport_scale(&rep, g, m, s, o));
	for (uint32_t i = 0; i < n; i++) {
		/* each plan's host tables are scratch: give them back */
		arena_temp tmp = arena_temp_begin(&m->permanent);
		struct render_options oi = *o;
		oi.width = sizes[i].width;
		oi.height = sizes[i].height;
		int st = renderer_plan_only(&r, g, m, s, &oi);
		if (st == 0)
			memreport_totals(&r.gm, oi.width, oi.height, &sizes[i]);
		renderer_destroy(&r);
		arena_temp_end(tmp);
		TRY(st);
	}
	if (mo->json) {
		memreport_print_json(stdout, &rep, sizes, n);
	} else {
		memreport_print(stdout, &rep);
		if (n)
			memreport_print_sizes(stdout, sizes, n, o->device_budget);
	}
	fflush(stdout);
	if (mo->svg) {
		if (n)
			TRY(memreport_write_svg(mo->svg, sizes, n, o->device_budget));
		else
			TRY(memreport_write_svg(mo->svg, &rep.total, 1, o->device_budget));
	}
	if (memreport_over(&rep))
		return over_message(&rep);
	return 0;
}

int
memreport_renderer_prepare(struct memreport *rep, struct renderer *r)
{
	struct mem *m = r->mem;
	memreport_collect(rep, &m->permanent, &r->gm, m, r->gm.allocated ? "allocated" : "plan", r->scene->name,
			  r->o.width, r->o.height, r->o.device_budget);
	/* the second plan is the report's scratch, not the run's: the peaks
	 * the arena is fitted to stay the run's */
	size_t peak = m->permanent.peak, heap_peak = m->driver.stats.peak;
	TRY(memreport_scale(rep, r->g, m, r->scene, &r->o));
	m->permanent.peak = peak > m->permanent.pos ? peak : m->permanent.pos;
	m->driver.stats.peak = heap_peak > m->driver.stats.current ? heap_peak : m->driver.stats.current;
	return 0;
}

int
memreport_renderer_print(FILE *out, struct memreport *rep, const struct renderer *r, bool json)
{
	memreport_collect_host(rep, r->mem, renderer_frame_scratch(r));
	if (json)
		memreport_print_json(out, rep, NULL, 0);
	else
		memreport_print(out, rep);
	fflush(out);
	return 0;
}
