/* test_heap: the TLSF heap (src/heap.c): alignment, stats, free/realloc,
 * exhaustion, coalescing, a long random fragmentation run. */
#include "heap.h"
#include "support.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define POOL (4u << 20)

static void *pool_mem;

static heap *
fresh(heap *h, size_t bytes)
{
	free(pool_mem);
	pool_mem = malloc(bytes);
	if (!pool_mem || heap_init(h, pool_mem, bytes) != 0) {
		fprintf(stderr, "test_heap: cannot set up a pool\n");
		exit(1);
	}
	return h;
}

/* xorshift64*: fixed seed, same sequence everywhere */
static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint64_t
rng(void)
{
	rng_state ^= rng_state >> 12;
	rng_state ^= rng_state << 25;
	rng_state ^= rng_state >> 27;
	return rng_state * 2685821657736338717ull;
}

TEST(init_rejects_tiny_pools)
{
	heap h;
	uint8_t buf[64];
	CHECK(heap_init(&h, buf, 16) == -1, "16 bytes accepted");
	CHECK(heap_init(&h, buf, 0) == -1, "0 bytes accepted");
	uint8_t *big = malloc(4096);
	CHECK(heap_init(&h, big + 3, 4000) == 0, "an unaligned 4000-byte pool rejected");
	CHECK(h.stats.capacity > 3800 && h.stats.capacity < 4000, "capacity %zu", h.stats.capacity);
	CHECK(heap_check(&h) == 0, "heap_check %d", heap_check(&h));
	free(big);
}

TEST(alignment_of_every_pointer)
{
	heap h;
	fresh(&h, POOL);
	void *ps[64];
	int n = 0;
	for (size_t align = 1; align <= 4096; align <<= 1) {
		for (size_t size = 1; size <= 300; size += 37) {
			void *p = heap_alloc(&h, size, align, 1);
			size_t want = align < 16 ? 16 : align;
			CHECK(p != NULL, "alloc %zu align %zu failed", size, align);
			CHECK(((uintptr_t)p & (want - 1)) == 0, "%p not aligned to %zu", p, want);
			if (p)
				memset(p, 0x5A, size);
			if (n < 64)
				ps[n++] = p;
			else
				heap_free(&h, p);
		}
		CHECK(heap_check(&h) == 0, "heap_check %d after align %zu", heap_check(&h), align);
	}
	for (int i = 0; i < n; i++)
		heap_free(&h, ps[i]);
	CHECK(heap_check(&h) == 0, "heap_check %d", heap_check(&h));
	CHECK(h.stats.live == 0 && h.stats.current == 0, "live %zu current %zu", h.stats.live,
	      h.stats.current);
	/* not a power of two: refused and counted */
	uint64_t f0 = h.stats.failures;
	CHECK(heap_alloc(&h, 16, 48, 0) == NULL, "align 48 accepted");
	CHECK(h.stats.failures == f0 + 1, "failure not counted");
}

TEST(scope_counters)
{
	heap h;
	fresh(&h, POOL);
	void *a = heap_alloc(&h, 100, 16, 0);
	void *b = heap_alloc(&h, 200, 64, 3);
	void *c = heap_alloc(&h, 50, 8, 99); /* out of range: OTHER */
	void *d = heap_alloc(&h, 70, 8, -1);
	CHECK(h.stats.scope_current[0] == 100, "scope 0 %zu", h.stats.scope_current[0]);
	CHECK(h.stats.scope_current[3] == 200, "scope 3 %zu", h.stats.scope_current[3]);
	CHECK(h.stats.scope_current[HEAP_SCOPE_OTHER] == 120, "other %zu",
	      h.stats.scope_current[HEAP_SCOPE_OTHER]);
	CHECK(h.stats.scope_allocs[HEAP_SCOPE_OTHER] == 2, "other allocs");
	CHECK(h.stats.current == 420 && h.stats.peak == 420 && h.stats.live == 4,
	      "current %zu peak %zu live %zu", h.stats.current, h.stats.peak, h.stats.live);
	heap_free(&h, b);
	CHECK(h.stats.current == 220 && h.stats.peak == 420, "after free: %zu %zu", h.stats.current,
	      h.stats.peak);
	CHECK(h.stats.scope_current[3] == 0 && h.stats.scope_peak[3] == 200, "scope 3 %zu/%zu",
	      h.stats.scope_current[3], h.stats.scope_peak[3]);
	/* realloc keeps the original scope, whatever scope is passed */
	a = heap_realloc(&h, a, 1000, 16, 4);
	CHECK(a && h.stats.scope_current[0] == 1000 && h.stats.scope_current[4] == 0,
	      "realloc scope: %zu %zu", h.stats.scope_current[0], h.stats.scope_current[4]);
	CHECK(heap_block_size(&h, a) == 1000, "block size %zu", heap_block_size(&h, a));
	heap_free(&h, a);
	heap_free(&h, c);
	heap_free(&h, d);
	CHECK(h.stats.live == 0 && h.stats.current == 0, "leftover");
	CHECK(h.stats.allocs - h.stats.frees == h.stats.live, "allocs %llu frees %llu",
	      (unsigned long long)h.stats.allocs, (unsigned long long)h.stats.frees);
	CHECK(heap_check(&h) == 0, "heap_check %d", heap_check(&h));
}

TEST(free_and_realloc_semantics)
{
	heap h;
	fresh(&h, POOL);
	heap_free(&h, NULL); /* no-op */
	CHECK(heap_alloc(&h, 0, 16, 0) == NULL, "size 0 gave a pointer");
	uint8_t *p = heap_realloc(&h, NULL, 64, 16, 2);
	CHECK(p != NULL && h.stats.live == 1, "realloc(NULL) did not allocate");
	for (int i = 0; i < 64; i++)
		p[i] = (uint8_t)i;
	/* grow in place: nothing after p is used yet */
	uint8_t *q = heap_realloc(&h, p, 4096, 16, 2);
	CHECK(q == p, "grow with a free neighbour moved %p -> %p", (void *)p, (void *)q);
	/* block the neighbour, then grow: must move and keep contents */
	uint8_t *wall = heap_alloc(&h, 32, 16, 0);
	uint8_t *r = heap_realloc(&h, q, 100000, 16, 2);
	CHECK(r != NULL && r != q, "grow past a used neighbour did not move");
	int same = 1;
	for (int i = 0; i < 64; i++)
		same &= r[i] == (uint8_t)i;
	CHECK(same, "contents lost across a moving realloc");
	/* shrink in place */
	uint8_t *s = heap_realloc(&h, r, 10, 16, 2);
	CHECK(s == r && heap_block_size(&h, s) == 10, "shrink moved or wrong size");
	same = 1;
	for (int i = 0; i < 10; i++)
		same &= s[i] == (uint8_t)i;
	CHECK(same, "contents lost across a shrink");
	CHECK(heap_check(&h) == 0, "heap_check %d", heap_check(&h));
	/* stricter alignment than the block has: moves */
	uint8_t *t = heap_realloc(&h, s, 20, 4096, 2);
	CHECK(t && ((uintptr_t)t & 4095) == 0 && t[9] == 9, "realloc to align 4096");
	/* size 0 frees */
	CHECK(heap_realloc(&h, t, 0, 16, 2) == NULL, "realloc 0 returned a pointer");
	heap_free(&h, wall);
	CHECK(h.stats.live == 0 && h.stats.current == 0, "live %zu", h.stats.live);
	/* a failed realloc leaves the block alone */
	uint8_t *u = heap_alloc(&h, 100, 16, 0);
	u[0] = 42;
	CHECK(heap_realloc(&h, u, (size_t)POOL * 2, 16, 0) == NULL, "oversize realloc succeeded");
	CHECK(u[0] == 42 && heap_block_size(&h, u) == 100, "failed realloc damaged the block");
	/* a foreign pointer is refused, not corrupted into the lists */
	int foreign = 0;
	heap_free(&h, &foreign);
	heap_free(&h, u);
	heap_free(&h, u); /* double free: refused */
	CHECK(h.stats.frees == h.stats.allocs, "frees %llu allocs %llu",
	      (unsigned long long)h.stats.frees, (unsigned long long)h.stats.allocs);
	CHECK(heap_check(&h) == 0, "heap_check %d", heap_check(&h));
}

TEST(exhaustion_and_coalescing)
{
	heap h;
	fresh(&h, 1u << 20);
	size_t cap = h.stats.capacity;
	void *ps[4096];
	int n = 0;
	while (n < 4096) {
		void *p = heap_alloc(&h, 1000, 16, 1);
		if (!p)
			break;
		ps[n++] = p;
	}
	CHECK(n > 900 && n < 4096, "%d blocks of 1000 in 1 MiB", n);
	CHECK(h.stats.failures == 1, "failures %llu", (unsigned long long)h.stats.failures);
	CHECK(heap_alloc(&h, cap, 16, 1) == NULL && h.stats.failures == 2, "full heap served cap");
	CHECK(heap_check(&h) == 0, "heap_check %d", heap_check(&h));
	/* free in an interleaved order so every merge case happens */
	for (int i = 0; i < n; i += 2)
		heap_free(&h, ps[i]);
	CHECK(heap_check(&h) == 0, "heap_check %d", heap_check(&h));
	for (int i = 1; i < n; i += 2)
		heap_free(&h, ps[i]);
	CHECK(heap_check(&h) == 0, "heap_check %d", heap_check(&h));
	/* everything merged back: the whole capacity is one block again */
	void *all = heap_alloc(&h, cap, 16, 0);
	CHECK(all != NULL, "cannot allocate the full capacity %zu after freeing all", cap);
	CHECK(heap_alloc(&h, 16, 16, 0) == NULL, "a block beyond the full capacity");
	heap_free(&h, all);
	CHECK(heap_alloc(&h, cap + 1, 16, 0) == NULL, "more than capacity");
	CHECK(heap_check(&h) == 0, "heap_check %d", heap_check(&h));
}

/* heap_shrink gives back the free end, never a used block: what is left is
 * a consistent heap of the new size that serves up to its capacity. */
TEST(shrink_cuts_the_free_end)
{
	heap h;
	fresh(&h, 1u << 20);
	void *a = heap_alloc(&h, 1000, 16, 1), *b = heap_alloc(&h, 5000, 64, 1), *c = heap_alloc(&h, 300, 16, 1);
	CHECK(a && b && c, "three blocks");
	heap_free(&h, b); /* a hole in the middle stays */
	size_t end_c = (size_t)((uint8_t *)c - h.base) + 300;
	size_t got = heap_shrink(&h, 64u << 10);
	CHECK(got >= (64u << 10) && got < (64u << 10) + 256, "shrunk to %zu, asked 65536", got);
	CHECK(h.size == got && h.stats.capacity < got, "size %zu capacity %zu", h.size, h.stats.capacity);
	CHECK(heap_check(&h) == 0, "heap_check %d after shrinking", heap_check(&h));
	CHECK(heap_alloc(&h, 100u << 10, 16, 1) == NULL, "100 KiB from a 64 KiB heap");
	void *big = heap_alloc(&h, 40u << 10, 16, 1);
	CHECK(big != NULL && (uint8_t *)big + (40u << 10) <= h.base + h.size, "40 KiB inside the shrunk heap");
	heap_free(&h, big);
	/* below the last used block: cut right after it, c stays whole */
	got = heap_shrink(&h, 16);
	CHECK(got > end_c && got < end_c + 256, "cut at %zu, c ends at %zu", got, end_c);
	CHECK(heap_block_size(&h, c) == 300 && heap_check(&h) == 0, "c or the heap damaged: check %d", heap_check(&h));
	/* asking for more than the heap has changes nothing */
	CHECK(heap_shrink(&h, 1u << 20) == got && heap_check(&h) == 0, "grew");
	heap_free(&h, a);
	heap_free(&h, c);
	CHECK(heap_check(&h) == 0 && h.stats.live == 0, "heap_check %d", heap_check(&h));
}

TEST(check_detects_corruption)
{
	heap h;
	fresh(&h, POOL);
	uint8_t *a = heap_alloc(&h, 100, 16, 0);
	uint8_t *b = heap_alloc(&h, 100, 16, 0);
	CHECK(heap_check(&h) == 0, "clean heap fails: %d", heap_check(&h));
	/* an overrun of a into b's header: flip bits in each of its words */
	int caught = 0;
	for (size_t off = 8; off <= 32; off += 8) {
		uint64_t saved;
		memcpy(&saved, b - off, 8);
		uint64_t junk = saved ^ 0x1230;
		memcpy(b - off, &junk, 8);
		caught += heap_check(&h) != 0;
		memcpy(b - off, &saved, 8);
	}
	CHECK(caught == 4, "heap_check caught %d of 4 corrupted header words", caught);
	CHECK(heap_check(&h) == 0, "restored heap fails");
	heap_free(&h, a);
	heap_free(&h, b);
}

struct slot {
	uint8_t *p;
	size_t size;
	uint8_t tag;
};

static int
pattern_ok(const struct slot *s)
{
	for (size_t i = 0; i < s->size; i++)
		if (s->p[i] != (uint8_t)(s->tag + i * 7))
			return 0;
	return 1;
}

static void
pattern_fill(struct slot *s)
{
	for (size_t i = 0; i < s->size; i++)
		s->p[i] = (uint8_t)(s->tag + i * 7);
}

TEST(fragmentation_random)
{
	heap h;
	fresh(&h, 8u << 20);
	enum { SLOTS = 512, OPS = 100000 };
	static struct slot slots[SLOTS];
	memset(slots, 0, sizeof(slots));
	int bad_pattern = 0, bad_align = 0, check_fail = 0;
	uint32_t max_lists = 0;
	for (int op = 0; op < OPS; op++) {
		struct slot *s = &slots[rng() % SLOTS];
		uint64_t r = rng();
		if (s->p && !pattern_ok(s))
			bad_pattern++;
		if (s->p && (r & 3) == 0) {
			/* realloc to a mixed size */
			size_t ns = 1 + (size_t)(rng() % ((r & 16) ? 40000 : 600));
			uint8_t *q = heap_realloc(&h, s->p, ns, 16, (int)(r % 5));
			if (q) {
				size_t keep = ns < s->size ? ns : s->size;
				s->p = q;
				s->size = keep;
				if (!pattern_ok(s))
					bad_pattern++;
				s->size = ns;
				pattern_fill(s);
			}
		} else if (s->p) {
			heap_free(&h, s->p);
			s->p = NULL;
		} else {
			/* mixed: mostly small, some medium, a few large; mixed alignment */
			size_t size = (r & 0x70) == 0 ? 1 + (size_t)(rng() % 200000)
				      : (r & 0x80) ? 1 + (size_t)(rng() % 4000)
						   : 1 + (size_t)(rng() % 128);
			size_t align = (size_t)1 << (rng() % 9);
			s->p = heap_alloc(&h, size, align, (int)(r % 7));
			if (h.search_lists > max_lists)
				max_lists = h.search_lists;
			if (s->p) {
				if (((uintptr_t)s->p & ((align < 16 ? 16 : align) - 1)) != 0)
					bad_align++;
				s->size = size;
				s->tag = (uint8_t)r;
				pattern_fill(s);
			}
		}
		if (op % 1000 == 999 && heap_check(&h) != 0)
			check_fail++;
	}
	CHECK(bad_pattern == 0, "%d blocks lost their contents", bad_pattern);
	CHECK(bad_align == 0, "%d misaligned", bad_align);
	CHECK(check_fail == 0, "heap_check failed %d times (now %d)", check_fail, heap_check(&h));
	/* O(1): each search reads the head of at most two lists (good fit + fallback) */
	CHECK(max_lists >= 1 && max_lists <= 2, "a search touched %u lists", max_lists);
	CHECK(h.stats.failures < 1000, "%llu failures in an 8 MiB heap",
	      (unsigned long long)h.stats.failures);
	printf("    fragmentation: peak %zu of %zu bytes, %llu allocs, %llu failures\n",
	       h.stats.peak, h.stats.capacity, (unsigned long long)h.stats.allocs,
	       (unsigned long long)h.stats.failures);
	for (int i = 0; i < SLOTS; i++)
		heap_free(&h, slots[i].p);
	CHECK(heap_check(&h) == 0, "heap_check %d", heap_check(&h));
	CHECK(h.stats.live == 0 && h.stats.current == 0, "live %zu", h.stats.live);
	CHECK(heap_alloc(&h, h.stats.capacity, 16, 0) != NULL, "no full block after the run");
}

int
main(void)
{
	RUN(init_rejects_tiny_pools);
	RUN(alignment_of_every_pointer);
	RUN(scope_counters);
	RUN(free_and_realloc_semantics);
	RUN(exhaustion_and_coalescing);
	RUN(shrink_cuts_the_free_end);
	RUN(check_detects_corruption);
	RUN(fragmentation_random);
	free(pool_mem);
	return test_summary("test_heap");
}
