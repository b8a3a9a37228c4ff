/* test_arena: src/arena.c: alignment, zeroing, overflow, temp scopes, reset,
 * and the fatal exhaustion path (in a child process); src/mem.c's
 * reservation sized from measured peaks. */
#include "arena.h"
#include "err.h"
#include "mem.h"
#include "support.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

TEST(alignment_1_to_4096)
{
	arena *a = test_arena(1 << 20);
	for (size_t align = 1; align <= 4096; align <<= 1) {
		/* an odd position first, so every alignment has to pad */
		CHECK(arena_try_push(a, 1, 3, 1) != NULL, "3 bytes");
		size_t before = a->pos;
		uint8_t *p = arena_try_push(a, 5, 7, align);
		CHECK(p != NULL, "align %zu failed", align);
		CHECK(((uintptr_t)p & (align - 1)) == 0, "%p not aligned to %zu", (void *)p, align);
		CHECK(p >= a->base + before && p < a->base + before + align, "pad beyond align %zu",
		      align);
		CHECK(a->pos == (size_t)(p - a->base) + 35, "pos %zu after 35 bytes", a->pos);
	}
	CHECK(arena_try_push(a, 1, 1, 3) == NULL, "align 3 accepted");
	CHECK(arena_try_push(a, 1, 1, 0) == NULL, "align 0 accepted");
	double *d = arena_push(a, double, 3);
	CHECK(((uintptr_t)d & (_Alignof(double) - 1)) == 0, "arena_push ignores _Alignof");
}

TEST(zeroed_memory)
{
	arena *a = test_arena(4096);
	uint8_t *p = arena_try_push(a, 1, 4096, 1);
	memset(p, 0xEE, 4096);
	arena_reset(a);
	uint8_t *q = arena_try_push(a, 1, 4096, 1);
	int nonzero = 0;
	for (int i = 0; i < 4096; i++)
		nonzero += q[i] != 0;
	CHECK(q == p && nonzero == 0, "%d stale bytes after reset", nonzero);
	/* after a temp scope too */
	arena_reset(a);
	arena_temp t = arena_temp_begin(a);
	memset(arena_try_push(a, 1, 100, 1), 0x77, 100);
	arena_temp_end(t);
	uint8_t *r = arena_try_push(a, 1, 100, 1);
	nonzero = 0;
	for (int i = 0; i < 100; i++)
		nonzero += r[i] != 0;
	CHECK(nonzero == 0, "%d stale bytes after a temp scope", nonzero);
	char *s = arena_strndup(a, "hello world", 5);
	CHECK(strcmp(s, "hello") == 0, "strndup gave '%s'", s);
}

TEST(overflow_returns_null)
{
	arena *a = test_arena(4096);
	CHECK(arena_try_push(a, SIZE_MAX / 2 + 1, 2, 1) == NULL, "elem*count wrapped to 0");
	CHECK(arena_try_push(a, (SIZE_MAX >> 4) + 3, 16, 1) == NULL, "elem*count wrapped to 32");
	CHECK(arena_try_push(a, SIZE_MAX, SIZE_MAX, 8) == NULL, "max*max");
	CHECK(a->pos == 0, "a failed push moved pos to %zu", a->pos);
	CHECK(arena_try_push(a, 1, 4097, 1) == NULL, "more than cap");
	CHECK(arena_try_push(a, 1, 4096, 1) != NULL, "exactly cap refused");
	CHECK(arena_try_push(a, 1, 1, 1) == NULL, "one byte past a full arena");
	CHECK(arena_try_push(a, 0, 5, 1) != NULL, "zero-size push refused");
}

TEST(temp_scopes_restore_pos)
{
	arena *a = test_arena(1 << 16);
	arena_try_push(a, 1, 10, 1);
	arena_temp outer = arena_temp_begin(a);
	arena_try_push(a, 1, 100, 16);
	arena_temp inner = arena_temp_begin(a);
	arena_try_push(a, 1, 1000, 64);
	size_t deep = a->pos;
	arena_temp_end(inner);
	CHECK(a->pos == inner.pos, "inner end: pos %zu, want %zu", a->pos, inner.pos);
	arena_temp_end(outer);
	CHECK(a->pos == 10, "outer end: pos %zu, want 10", a->pos);
	CHECK(a->peak == deep, "peak %zu, want %zu", a->peak, deep);
}

TEST(reset_keeps_peak)
{
	arena *a = test_arena(1 << 16);
	arena_try_push(a, 1, 5000, 1);
	arena_reset(a);
	CHECK(a->pos == 0 && a->peak == 5000, "pos %zu peak %zu", a->pos, a->peak);
	arena_try_push(a, 1, 100, 1);
	CHECK(a->peak == 5000, "peak dropped to %zu", a->peak);
	CHECK(arena_left(a) == (1 << 16) - 100, "left %zu", arena_left(a));
}

/* With a == NULL only says on which line the fatal push is. */
static void
push_too_much(arena *a, int *line)
{
	*line = __LINE__ + 2;
	if (a)
		(void)arena_push(a, uint32_t, 250);
}

TEST(exhaustion_is_fatal_and_explained)
{
	int fds[2];
	if (pipe(fds) != 0)
		SKIP("pipe failed");
	fflush(stdout);
	pid_t pid = fork();
	if (pid < 0)
		SKIP("fork failed");
	if (pid == 0) {
		close(fds[0]);
		dup2(fds[1], 2);
		static uint8_t mem[1000];
		arena a;
		arena_init(&a, "frame", mem, sizeof(mem));
		(void)arena_push(&a, uint8_t, 600);
		int line;
		push_too_much(&a, &line);
		fprintf(stderr, "survived the push at line %d\n", line);
		_exit(0);
	}
	close(fds[1]);
	char buf[1024];
	size_t n = 0;
	ssize_t r;
	while (n < sizeof(buf) - 1 && (r = read(fds[0], buf + n, sizeof(buf) - 1 - n)) > 0)
		n += (size_t)r;
	buf[n] = '\0';
	close(fds[0]);
	int st = 0;
	waitpid(pid, &st, 0);
	CHECK(WIFEXITED(st) && WEXITSTATUS(st) == FAUST_EXIT_MEMORY, "child status %d, want exit 5",
	      st);
	CHECK(strstr(buf, "'frame'") != NULL, "arena not named: %s", buf);
	char where[128];
	int line;
	push_too_much(NULL, &line);
	snprintf(where, sizeof(where), "test_arena.c:%d", line);
	CHECK(strstr(buf, where) != NULL, "no %s in: %s", where, buf);
	CHECK(strstr(buf, "needed 1000 bytes") != NULL, "bytes needed missing: %s", buf);
	CHECK(strstr(buf, "400 of 1000 left") != NULL, "bytes left missing: %s", buf);
	CHECK(strstr(buf, "--arena-mib") != NULL, "option missing: %s", buf);
}

/* mem_mib_for: a reservation sized from measured peaks holds each of them
 * in its part, with MEM_MARGIN_PCT to spare, and is the smallest that does
 * (in whole MiB): mem_init of that size gives parts at least that big. */
TEST(reservation_from_peaks)
{
	const size_t MiB = (size_t)1 << 20;
	const size_t cases[][3] = {{36 * MiB, 0, 3 * MiB}, {1 * MiB, 3 * MiB, 1 * MiB}, {0, 0, 90 * MiB}, {0, 0, 0}};
	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		const size_t *c = cases[i];
		size_t mib = mem_mib_for(c[0], c[1], c[2]);
		struct mem m;
		CHECK(mem_init(&m, mib) == 0, "mem_init(%zu)", mib);
		double room = 1.0 + MEM_MARGIN_PCT / 100.0;
		CHECK((double)m.permanent.cap >= (double)c[0] * room * 0.999 && (double)m.frame.cap >= (double)c[1] * room * 0.999 &&
			      (double)m.driver.stats.capacity >= (double)c[2] * room * 0.99,
		      "case %zu: %zu MiB does not hold the peaks with %d%% room", i, mib, MEM_MARGIN_PCT);
		mem_finish(&m);
		/* one MiB less would not (unless the minimum) */
		if (mib > MEM_MIN_MIB) {
			size_t less = (mib - 1) << 20;
			bool fits = (double)(less - less / MEM_FRAME_SHARE - less / MEM_DRIVER_SHARE) >= (double)c[0] * room &&
				    (double)(less / MEM_FRAME_SHARE) >= (double)c[1] * room &&
				    (double)(less / MEM_DRIVER_SHARE) >= (double)c[2] * room;
			CHECK(!fits, "case %zu: %zu MiB is not the smallest", i, mib);
		}
	}
	CHECK(mem_mib_for(0, 0, 0) == MEM_MIN_MIB, "nothing measured: the minimum");
}

/* Bytes mapped, and resident, of [lo, hi) (from /proc/self/smaps). */
static void
mapped_in(uintptr_t lo, uintptr_t hi, size_t *mapped, size_t *rss)
{
	*mapped = *rss = 0;
	FILE *f = fopen("/proc/self/smaps", "r");
	if (!f)
		return;
	char line[512];
	bool in = false;
	while (fgets(line, sizeof(line), f)) {
		unsigned long a, b, kb;
		if (sscanf(line, "%lx-%lx ", &a, &b) == 2 && strchr(line, '-') < strchr(line, ' ')) {
			in = a >= lo && b <= hi;
			if (in)
				*mapped += b - a;
		} else if (in && sscanf(line, "Rss: %lu kB", &kb) == 1) {
			*rss += kb << 10;
		}
	}
	fclose(f);
}

/* --arena-mib plan: start-up runs in the ceiling; mem_fit makes each part
 * its need + MEM_MARGIN_PCT + MEM_FLOOR_MIB and unmaps the rest, so that
 * what is mapped is the plan's size, and a part stops at it. */
TEST(plan_mode_fits_the_parts)
{
	const size_t MiB = (size_t)1 << 20;
	struct mem m;
	CHECK(mem_init(&m, MEM_PLAN) == 0, "mem_init(plan)");
	CHECK(m.plan && !m.fitted && m.size >= (size_t)MEM_CEILING_MIN_MIB * MiB, "ceiling %zu B", m.size);
	uint8_t *kept = arena_push(&m.permanent, uint8_t, 3 * MiB);
	memset(kept, 1, 3 * MiB);
	arena_temp t = arena_temp_begin(&m.permanent);
	memset(arena_push(&m.permanent, uint8_t, 20 * MiB), 2, 20 * MiB); /* a set-up peak: touched, then popped */
	arena_temp_end(t);
	void *d = heap_alloc(&m.driver, 2 * MiB, 16, 4);
	void *e = heap_alloc(&m.driver, 1 * MiB, 16, 1);
	CHECK(d && e, "driver allocations");
	heap_free(&m.driver, e);
	struct mem_plan need;
	mem_need(&m, 5000, 4 * MiB, &need);
	CHECK(need.permanent == m.permanent.peak && need.frame == 5000 && need.driver == 3 * MiB,
	      "need %zu %zu %zu", need.permanent, need.frame, need.driver);
	mem_fit(&m, 5000, 4 * MiB);
	CHECK(m.fitted, "not fitted");
	double room = 1.0 + MEM_MARGIN_PCT / 100.0;
	/* each part: its need with the stated room, to a page */
	CHECK(m.permanent.cap == mem_part_size(need.permanent) &&
		      (double)m.permanent.cap >= (double)need.permanent * room + (double)MEM_FLOOR_MIB * MiB,
	      "permanent cap %zu for a peak of %zu", m.permanent.cap, need.permanent);
	CHECK(m.frame.cap == mem_part_size(5000), "frame cap %zu", m.frame.cap);
	CHECK(m.driver.size <= mem_part_size(need.driver) && m.driver.size + 4096 > mem_part_size(need.driver) &&
		      heap_check(&m.driver) == 0,
	      "driver heap %zu B for a peak of %zu (check %d)", m.driver.size, need.driver, heap_check(&m.driver));
	size_t cap = mem_capacity(&m), plan = mem_plan_size(&need);
	CHECK(cap <= plan && cap + 4096 > plan, "capacity %zu, the plan's size %zu", cap, plan);
	/* what is mapped of the reservation is the plan's size; resident no more */
	size_t mapped, rss;
	mapped_in((uintptr_t)m.base, (uintptr_t)m.base + m.size, &mapped, &rss);
	CHECK(mapped >= cap && mapped < cap + 3 * 4096, "%zu B mapped after the fit, capacity %zu", mapped, cap);
	/* the 3 MiB kept and at most the heap's 3 MiB (poison builds touch
	 * what it hands out and frees), not the 20 MiB popped */
	CHECK(rss <= 7 * MiB, "%zu B resident: the popped set-up peak was not given back", rss);
	CHECK(kept[0] == 1 && kept[3 * MiB - 1] == 1, "kept data lost");
	/* the parts stop at their sizes */
	CHECK(arena_try_push(&m.permanent, 1, arena_left(&m.permanent) + 1, 1) == NULL, "permanent past its cap");
	CHECK(arena_try_push(&m.permanent, 1, arena_left(&m.permanent), 1) != NULL, "permanent up to its cap");
	CHECK(heap_alloc(&m.driver, m.driver.size, 16, 1) == NULL, "driver heap past its size");
	mem_finish(&m);
	/* --arena-mib N: fixed; mem_fit leaves it */
	CHECK(mem_init(&m, 8) == 0 && !m.plan && m.size == 8 * MiB, "mem_init(8)");
	size_t before = mem_capacity(&m);
	mem_fit(&m, 0, 0);
	CHECK(!m.fitted && mem_capacity(&m) == before, "a fixed arena was fitted");
	mem_finish(&m);
}

int
main(void)
{
	RUN(alignment_1_to_4096);
	RUN(zeroed_memory);
	RUN(overflow_returns_null);
	RUN(temp_scopes_restore_pos);
	RUN(reset_keeps_peak);
	RUN(exhaustion_is_fatal_and_explained);
	RUN(reservation_from_peaks);
	RUN(plan_mode_fits_the_parts);
	return test_summary("test_arena");
}
