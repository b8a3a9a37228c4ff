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
	return test_summary("test_arena");
}
