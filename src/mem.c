/* mem.c: the single reservation (see mem.h). */
#include "mem.h"

#include "err.h"

#include <errno.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#define MIB ((size_t)1 << 20)

static size_t
page_size(void)
{
	long p = sysconf(_SC_PAGESIZE);
	return p > 0 ? (size_t)p : 4096;
}

static size_t
page_up(size_t v)
{
	size_t p = page_size();
	return (v + p - 1) / p * p;
}

/* Plan mode's ceiling: the machine's memory, in whole MiB (start-up can
 * use no more than that anyway); 0 if unknown. */
static size_t
ceiling_bytes(void)
{
	long pages = sysconf(_SC_PHYS_PAGES);
	if (pages <= 0)
		return 0;
	size_t b = (size_t)pages * page_size();
	return b / MIB * MIB;
}

/* mmap rather than malloc: one reservation, page-aligned, and src/ never
 * links the libc allocator (tests/unit/no_libc_alloc.sh checks). Plan
 * mode maps address space only (MAP_NORESERVE) and halves a refused
 * ceiling (a strict overcommit policy counts it all). */
static int
reserve(struct mem *m, size_t mib)
{
	int flags = MAP_PRIVATE | MAP_ANONYMOUS | (m->plan ? MAP_NORESERVE : 0);
	size_t want = m->plan ? ceiling_bytes() : mib * MIB;
	if (m->plan && want < (size_t)MEM_CEILING_MIN_MIB * MIB)
		want = (size_t)MEM_CEILING_MIN_MIB * MIB;
	for (;;) {
		void *p = mmap(NULL, want, PROT_READ | PROT_WRITE, flags, -1, 0);
		if (p != MAP_FAILED) {
			m->base = p;
			m->size = want;
			return 0;
		}
		if (!m->plan || want / 2 < (size_t)MEM_CEILING_MIN_MIB * MIB)
			break;
		want = want / 2 / MIB * MIB;
	}
	if (m->plan)
		return err_fail(FAUST_EXIT_MEMORY, "cannot reserve address space for the arena (%zu MiB): %s "
				"(set its size with --arena-mib N)", want / MIB, strerror(errno));
	return err_fail(FAUST_EXIT_MEMORY, "cannot reserve the %zu MiB arena: %s (lower --arena-mib)", mib,
			strerror(errno));
}

int
mem_init(struct mem *m, size_t mib)
{
	memset(m, 0, sizeof(*m));
	m->plan = mib == MEM_PLAN;
	TRY(reserve(m, mib));
	m->frame_max = m->size / MEM_FRAME_SHARE;
	m->driver_max = m->size / MEM_DRIVER_SHARE;
	m->permanent_max = m->size - m->frame_max - m->driver_max;
	uint8_t *at = m->base;
	/* plan mode: poisoning the ceiling would touch all of it */
	void (*init)(arena *, const char *, void *, size_t) = m->plan ? arena_init_untouched : arena_init;
	init(&m->permanent, "permanent", at, m->permanent_max);
	at += m->permanent_max;
	init(&m->frame, "frame", at, m->frame_max);
	at += m->frame_max;
	if (heap_init(&m->driver, at, m->driver_max) != 0)
		return err_fail(FAUST_EXIT_MEMORY, "driver heap of %zu bytes is too small", m->driver_max);
	return 0;
}

void
mem_need(const struct mem *m, size_t frame_need, size_t extra, struct mem_plan *need)
{
	need->permanent = m->permanent.peak > m->permanent.pos + extra ? m->permanent.peak : m->permanent.pos + extra;
	need->frame = m->frame.peak > frame_need ? m->frame.peak : frame_need;
	need->driver = m->driver.stats.peak;
}

size_t
mem_part_size(size_t need)
{
	return page_up(need + need / 100 * MEM_MARGIN_PCT + (size_t)MEM_FLOOR_MIB * MIB);
}

size_t
mem_plan_size(const struct mem_plan *need)
{
	return mem_part_size(need->permanent) + mem_part_size(need->frame) + mem_part_size(need->driver);
}

/* A part at start with max bytes of the mapping keeps cap of them: the
 * pages from used up to cap hold nothing and go back to the system, the
 * ones past cap are unmapped. */
static void
give_back(uint8_t *start, size_t max, size_t used, size_t cap)
{
	size_t keep = page_up(cap), from = page_up(used);
	if (keep < max)
		munmap(start + keep, max - keep);
	if (from < keep && from < max)
		madvise(start + from, (keep < max ? keep : max) - from, MADV_DONTNEED);
}

void
mem_fit(struct mem *m, size_t frame_need, size_t extra)
{
	if (!m->plan || m->fitted)
		return;
	struct mem_plan need;
	mem_need(m, frame_need, extra, &need);
	size_t p = mem_part_size(need.permanent), f = mem_part_size(need.frame), d = mem_part_size(need.driver);
	p = arena_limit(&m->permanent, p < m->permanent_max ? p : m->permanent_max);
	f = arena_limit(&m->frame, f < m->frame_max ? f : m->frame_max);
	d = heap_shrink(&m->driver, d);
	give_back(m->permanent.base, m->permanent_max, m->permanent.pos, p);
	give_back(m->frame.base, m->frame_max, m->frame.pos, f);
	give_back(m->driver.base, m->driver_max, d, d);
	m->fitted = true;
}

size_t
mem_capacity(const struct mem *m)
{
	return m->permanent.cap + m->frame.cap + m->driver.size;
}

size_t
mem_mib_for(size_t permanent, size_t frame, size_t driver)
{
	/* the permanent arena's share is what the other two leave: 1 - 1/16 - 1/2 */
	const size_t whole = MEM_FRAME_SHARE * MEM_DRIVER_SHARE;
	size_t need = permanent * whole / (whole - MEM_DRIVER_SHARE - MEM_FRAME_SHARE);
	if (frame * MEM_FRAME_SHARE > need)
		need = frame * MEM_FRAME_SHARE;
	if (driver * MEM_DRIVER_SHARE > need)
		need = driver * MEM_DRIVER_SHARE;
	need += need / 100 * MEM_MARGIN_PCT;
	size_t mib = (need + MIB - 1) >> 20;
	return mib < MEM_MIN_MIB ? MEM_MIN_MIB : mib;
}

void
mem_finish(struct mem *m)
{
	if (m->base)
		munmap(m->base, m->size); /* the fit's holes included */
	memset(m, 0, sizeof(*m));
}
