/* mem.c: the single reservation (see mem.h). */
#include "mem.h"

#include "err.h"

#include <errno.h>
#include <string.h>
#include <sys/mman.h>

int
mem_init(struct mem *m, size_t mib)
{
	memset(m, 0, sizeof(*m));
	if (mib < MEM_MIN_MIB)
		return err_fail(FAUST_EXIT_MEMORY, "--arena-mib %zu is below the minimum of %d MiB", mib,
				MEM_MIN_MIB);
	m->size = mib << 20;
	/* mmap rather than malloc: one reservation, page-aligned, and src/ never
	 * links the libc allocator (tests/unit/no_libc_alloc.sh checks). */
	void *p = mmap(NULL, m->size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
	if (p == MAP_FAILED)
		return err_fail(FAUST_EXIT_MEMORY, "cannot reserve the %zu MiB arena: %s (lower --arena-mib)",
				mib, strerror(errno));
	m->base = p;
	size_t frame = m->size / MEM_FRAME_SHARE;
	size_t driver = m->size / MEM_DRIVER_SHARE;
	size_t permanent = m->size - frame - driver;
	uint8_t *at = p;
	arena_init(&m->permanent, "permanent", at, permanent);
	at += permanent;
	arena_init(&m->frame, "frame", at, frame);
	at += frame;
	if (heap_init(&m->driver, at, driver) != 0)
		return err_fail(FAUST_EXIT_MEMORY, "driver heap of %zu bytes is too small", driver);
	return 0;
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
	size_t mib = (need + (1u << 20) - 1) >> 20;
	return mib < MEM_MIN_MIB ? MEM_MIN_MIB : mib;
}

void
mem_finish(struct mem *m)
{
	if (m->base)
		munmap(m->base, m->size);
	memset(m, 0, sizeof(*m));
}
