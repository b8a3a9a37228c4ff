/* heap.c: two-level segregated fit allocator (TLSF, Masmano et al. 2004).
 *
 * Memory is a row of physical blocks that tile [base, base + size) exactly,
 * ended by a zero-size sentinel header. Every block starts with a header:
 * the size of its physical predecessor (the boundary tag that makes
 * coalescing O(1)), its own size with a FREE bit, then either the free-list
 * links (free) or the requested size and scope (used). The payload follows
 * the header, so a block at a 16-aligned address serves 16-aligned memory.
 *
 * Free blocks are kept in lists indexed by (fl, sl): fl = floor(log2(size))
 * and sl = the next HEAP_SL_LOG2 bits of the size; sizes below SMALL_SIZE
 * map linearly into class 0. Bitmaps say which lists are non-empty, so a
 * search is a few ctz instructions. Invariants (heap_check tests them): no
 * two free blocks are physical neighbours; each free block is in exactly the
 * list its size maps to.
 *
 * Alignment above 16: search for size + align + MIN_BLOCK, then split the
 * front gap off as a free block, so the payload starts right after a real
 * header and heap_free needs no padding record.
 */
#include "heap.h"

#include "err.h"

#include <string.h>

#define ALIGN_LOG2 4
#define ALIGN ((size_t)1 << ALIGN_LOG2)
#define FREE_BIT ((size_t)1)
#define USED_MAGIC 0x48454150u /* "HEAP": catches frees of foreign or freed pointers */
/* Sizes below this map linearly: class 0 has HEAP_SL_COUNT lists of ALIGN steps. */
#define FL_SHIFT (HEAP_SL_LOG2 + ALIGN_LOG2)
#define SMALL_SIZE ((size_t)1 << FL_SHIFT)
/* Largest pool: keeps every block's class below HEAP_FL_COUNT. */
#define MAX_POOL ((uint64_t)1 << (HEAP_FL_COUNT + FL_SHIFT - 2))
/* When the rounded-up (good-fit) search finds nothing, this many blocks of
 * the request's own list are tried, so that the largest free block can still
 * be handed out whole. Bounded, so the search stays O(1). */
#define FALLBACK_SCAN 8

struct blk {
	size_t prev_size; /* bytes of the physical predecessor; 0: first block */
	size_t size;      /* bytes of this block including header; bit 0: free */
	union {
		struct {
			struct blk *next, *prev;
		} f;
		struct {
			size_t req;     /* requested bytes */
			uint32_t scope; /* 0..HEAP_SCOPES-1 */
			uint32_t magic; /* USED_MAGIC */
		} u;
	} x;
};

#define HDR ((sizeof(struct blk) + ALIGN - 1) & ~(ALIGN - 1))
#define MIN_BLOCK (HDR + ALIGN)

_Static_assert(HDR % ALIGN == 0, "headers keep payloads 16-aligned");
_Static_assert(HEAP_SL_COUNT <= 32, "sl_bitmap is 32 bits wide");
_Static_assert(HEAP_FL_COUNT <= 64, "fl_bitmap is 64 bits wide");

static size_t
blk_size(const struct blk *b)
{
	return b->size & ~FREE_BIT;
}

static int
blk_free(const struct blk *b)
{
	return (b->size & FREE_BIT) != 0;
}

static struct blk *
blk_next(const struct blk *b)
{
	return (struct blk *)((uintptr_t)b + blk_size(b));
}

static struct blk *
blk_prev(const struct blk *b)
{
	return b->prev_size ? (struct blk *)((uintptr_t)b - b->prev_size) : NULL;
}

static void *
blk_payload(const struct blk *b)
{
	return (void *)((uintptr_t)b + HDR);
}

static int
floor_log2(size_t v)
{
	return 63 - __builtin_clzll((unsigned long long)v);
}

static size_t
round_up(size_t v, size_t a)
{
	return (v + a - 1) & ~(a - 1);
}

/* The list a free block of `size` bytes lives in. */
static void
mapping_insert(size_t size, int *fl, int *sl)
{
	if (size < SMALL_SIZE) {
		*fl = 0;
		*sl = (int)(size >> ALIGN_LOG2);
	} else {
		int f = floor_log2(size);
		*sl = (int)((size >> (f - HEAP_SL_LOG2)) ^ (size_t)HEAP_SL_COUNT);
		*fl = f - FL_SHIFT + 1;
	}
}

static int
scope_index(int scope)
{
	return scope >= 0 && scope < HEAP_SCOPES ? scope : HEAP_SCOPE_OTHER;
}

static void
list_insert(heap *h, struct blk *b)
{
	int fl, sl;
	mapping_insert(blk_size(b), &fl, &sl);
	struct blk *head = h->free_lists[fl][sl];
	b->x.f.prev = NULL;
	b->x.f.next = head;
	if (head)
		head->x.f.prev = b;
	h->free_lists[fl][sl] = b;
	h->sl_bitmap[fl] |= 1u << sl;
	h->fl_bitmap |= 1ull << fl;
}

static void
list_remove(heap *h, struct blk *b)
{
	int fl, sl;
	mapping_insert(blk_size(b), &fl, &sl);
	struct blk *n = b->x.f.next, *p = b->x.f.prev;
	if (n)
		n->x.f.prev = p;
	if (p) {
		p->x.f.next = n;
	} else {
		h->free_lists[fl][sl] = n;
		if (!n) {
			h->sl_bitmap[fl] &= ~(1u << sl);
			if (!h->sl_bitmap[fl])
				h->fl_bitmap &= ~(1ull << fl);
		}
	}
}

/* A free block of at least size bytes, still in its list; NULL if none. */
static struct blk *
find_free(heap *h, size_t size)
{
	int fl, sl;
	size_t rounded = size;
	if (size >= SMALL_SIZE)
		rounded += ((size_t)1 << (floor_log2(size) - HEAP_SL_LOG2)) - 1;
	mapping_insert(rounded, &fl, &sl);
	if (fl < HEAP_FL_COUNT) {
		uint32_t sl_map = h->sl_bitmap[fl] & (~0u << sl);
		if (!sl_map) {
			uint64_t fl_map = h->fl_bitmap & (~0ull << (fl + 1));
			if (fl_map) {
				fl = __builtin_ctzll(fl_map);
				sl_map = h->sl_bitmap[fl];
			}
		}
		if (sl_map) {
			sl = __builtin_ctzll(sl_map);
			h->search_lists++;
			return h->free_lists[fl][sl];
		}
	}
	/* Good fit failed; every block of size's own list may still fit. */
	mapping_insert(size, &fl, &sl);
	if (fl >= HEAP_FL_COUNT)
		return NULL;
	h->search_lists++;
	struct blk *b = h->free_lists[fl][sl];
	for (int i = 0; b && i < FALLBACK_SCAN; i++, b = b->x.f.next)
		if (blk_size(b) >= size)
			return b;
	return NULL;
}

/* b (not in any list) becomes free: merge with free neighbours, list it. */
static void
release(heap *h, struct blk *b)
{
	b->size |= FREE_BIT;
	struct blk *p = blk_prev(b);
	if (p && blk_free(p)) {
		list_remove(h, p);
		p->size += blk_size(b);
		b = p;
	}
	struct blk *n = blk_next(b);
	if (blk_free(n)) {
		list_remove(h, n);
		b->size += blk_size(n);
	}
	blk_next(b)->prev_size = blk_size(b);
	list_insert(h, b);
}

/* Shrink used block b to need bytes if the rest can form a block. */
static void
trim(heap *h, struct blk *b, size_t need)
{
	size_t sz = blk_size(b);
	if (sz - need < MIN_BLOCK)
		return;
	struct blk *r = (struct blk *)((uintptr_t)b + need);
	b->size = need; /* used: no FREE bit */
	r->prev_size = need;
	r->size = sz - need;
	blk_next(r)->prev_size = sz - need;
	release(h, r);
}

static void
poison(void *p, size_t n)
{
#ifdef FAUST_POISON
	memset(p, 0xA5, n);
#else
	(void)p;
	(void)n;
#endif
}

static void
stats_add(heap *h, int scope, size_t req)
{
	struct heap_stats *s = &h->stats;
	s->current += req;
	if (s->current > s->peak)
		s->peak = s->current;
	s->scope_current[scope] += req;
	if (s->scope_current[scope] > s->scope_peak[scope])
		s->scope_peak[scope] = s->scope_current[scope];
	s->allocs++;
	s->scope_allocs[scope]++;
}

static void
stats_sub(heap *h, int scope, size_t req)
{
	h->stats.current -= req;
	h->stats.scope_current[scope] -= req;
	h->stats.frees++;
}

/* The used block behind payload p, or NULL if p is not one of ours. */
static struct blk *
owned(const heap *h, const void *p)
{
	uintptr_t a = (uintptr_t)p, lo = (uintptr_t)h->base;
	if (a < lo + HDR || a >= lo + h->size || (a - lo) % ALIGN != 0)
		return NULL;
	struct blk *b = (struct blk *)(a - HDR);
	if (blk_free(b) || b->x.u.magic != USED_MAGIC)
		return NULL;
	return b;
}

int
heap_init(heap *h, void *mem, size_t size)
{
	memset(h, 0, sizeof(*h));
	uintptr_t start = round_up((uintptr_t)mem, ALIGN);
	if (start < (uintptr_t)mem || start - (uintptr_t)mem > size)
		return -1;
	size_t total = (size - (size_t)(start - (uintptr_t)mem)) & ~(ALIGN - 1);
	if ((uint64_t)total > MAX_POOL)
		total = (size_t)MAX_POOL;
	if (total < MIN_BLOCK + HDR)
		return -1;
	h->base = (uint8_t *)start;
	h->size = total;
	struct blk *first = (struct blk *)start;
	first->prev_size = 0;
	first->size = total - HDR;
	struct blk *sentinel = blk_next(first);
	sentinel->prev_size = total - HDR;
	sentinel->size = 0; /* used, size 0: the walk's end */
	h->stats.capacity = total - 2 * HDR;
	release(h, first);
	return 0;
}

size_t
heap_shrink(heap *h, size_t size)
{
	uintptr_t lo = (uintptr_t)h->base;
	struct blk *sentinel = (struct blk *)(lo + h->size - HDR);
	struct blk *last = (struct blk *)((uintptr_t)sentinel - sentinel->prev_size);
	if (!blk_free(last))
		return h->size;
	/* the new sentinel: a whole free block before it, or none if the cut
	 * would leave less than one (then the block ends at the old place) */
	uintptr_t cut = lo + (round_up(size, ALIGN) > HDR ? round_up(size, ALIGN) - HDR : 0);
	if (cut < (uintptr_t)last + MIN_BLOCK)
		cut = (uintptr_t)last + MIN_BLOCK;
	if (cut >= (uintptr_t)sentinel)
		return h->size;
	list_remove(h, last);
	last->size = (size_t)(cut - (uintptr_t)last); /* still free: no free neighbour before it */
	struct blk *end = (struct blk *)cut;
	end->prev_size = blk_size(last);
	end->size = 0;
	h->size = (size_t)(cut - lo) + HDR;
	h->stats.capacity = h->size - 2 * HDR;
	last->size |= FREE_BIT;
	list_insert(h, last);
	return h->size;
}

void *
heap_alloc(heap *h, size_t size, size_t align, int scope)
{
	h->search_lists = 0;
	if (size == 0)
		return NULL;
	if (align == 0 || (align & (align - 1)) != 0 || size > h->size || align > h->size) {
		h->stats.failures++;
		return NULL;
	}
	if (align < ALIGN)
		align = ALIGN;
	size_t need = round_up(size, ALIGN) + HDR;
	/* Room for a front gap that is either empty or a whole block. */
	size_t search = align > ALIGN ? need + align + MIN_BLOCK : need;
	struct blk *b = find_free(h, search);
	if (!b) {
		h->stats.failures++;
		return NULL;
	}
	list_remove(h, b);
	b->size &= ~FREE_BIT;
	if (align > ALIGN) {
		uintptr_t user = round_up((uintptr_t)b + HDR, align);
		size_t gap = (size_t)(user - HDR - (uintptr_t)b);
		if (gap != 0 && gap < MIN_BLOCK)
			gap += align;
		if (gap) {
			size_t sz = blk_size(b);
			struct blk *g = b;
			b = (struct blk *)((uintptr_t)g + gap);
			b->prev_size = gap;
			b->size = sz - gap;
			blk_next(b)->prev_size = sz - gap;
			g->size = gap;
			/* g's predecessor is used: b was free, so it had no free neighbour. */
			release(h, g);
		}
	}
	trim(h, b, need);
	int s = scope_index(scope);
	b->x.u.req = size;
	b->x.u.scope = (uint32_t)s;
	b->x.u.magic = USED_MAGIC;
	stats_add(h, s, size);
	h->stats.live++;
	poison(blk_payload(b), size);
	return blk_payload(b);
}

void
heap_free(heap *h, void *p)
{
	if (!p)
		return;
	struct blk *b = owned(h, p);
	if (!b) {
		(void)err_fail(FAUST_EXIT_FAIL, "heap: free of %p, which it did not hand out", p);
		return;
	}
	stats_sub(h, (int)b->x.u.scope, b->x.u.req);
	h->stats.live--;
	b->x.u.magic = 0;
	poison(p, blk_size(b) - HDR);
	release(h, b);
}

void *
heap_realloc(heap *h, void *p, size_t size, size_t align, int scope)
{
	if (!p)
		return heap_alloc(h, size, align, scope);
	if (size == 0) {
		heap_free(h, p);
		return NULL;
	}
	struct blk *b = owned(h, p);
	if (!b || align == 0 || (align & (align - 1)) != 0 || size > h->size) {
		h->stats.failures++;
		return NULL;
	}
	size_t old = b->x.u.req;
	int s = (int)b->x.u.scope;
	size_t need = round_up(size, ALIGN) + HDR;
	int in_place = 0;
	if (((uintptr_t)p & (align - 1)) != 0) {
		in_place = 0; /* a stricter alignment than the block has: move */
	} else if (need <= blk_size(b)) {
		in_place = 1;
	} else {
		struct blk *n = blk_next(b);
		if (blk_free(n) && blk_size(b) + blk_size(n) >= need) {
			list_remove(h, n);
			b->size = blk_size(b) + blk_size(n);
			blk_next(b)->prev_size = b->size;
			in_place = 1;
		}
	}
	if (in_place) {
		trim(h, b, need);
		/* Counted as one free and one alloc, so live == allocs - frees. */
		stats_sub(h, s, old);
		stats_add(h, s, size);
		b->x.u.req = size;
		if (size > old)
			poison((uint8_t *)p + old, size - old);
		return p;
	}
	void *q = heap_alloc(h, size, align, s);
	if (!q)
		return NULL; /* p stays valid, as with realloc */
	memcpy(q, p, old < size ? old : size);
	heap_free(h, p);
	return q;
}

size_t
heap_block_size(const heap *h, const void *p)
{
	const struct blk *b = p ? owned(h, p) : NULL;
	return b ? b->x.u.req : 0;
}

/* Returns 0, or the source line of the first invariant that fails. */
int
heap_check(const heap *h)
{
	uintptr_t lo = (uintptr_t)h->base;
	uintptr_t end = lo + h->size - HDR; /* sentinel */
	size_t expect_prev = 0, free_blocks = 0, used = 0, cur = 0;
	size_t scope_cur[HEAP_SCOPES] = {0};
	int prev_free = 0;
	const struct blk *b = (const struct blk *)lo;
	while ((uintptr_t)b != end) {
		size_t sz = blk_size(b);
		if ((uintptr_t)b > end || sz < MIN_BLOCK || sz % ALIGN != 0 || sz > end - (uintptr_t)b)
			return __LINE__;
		if (b->prev_size != expect_prev)
			return __LINE__;
		if (blk_free(b)) {
			if (prev_free)
				return __LINE__;
			free_blocks++;
		} else {
			if (b->x.u.magic != USED_MAGIC || b->x.u.req > sz - HDR ||
			    b->x.u.scope >= HEAP_SCOPES)
				return __LINE__;
			used++;
			cur += b->x.u.req;
			scope_cur[b->x.u.scope] += b->x.u.req;
		}
		prev_free = blk_free(b);
		expect_prev = sz;
		b = blk_next(b);
	}
	if (b->size != 0 || b->prev_size != expect_prev)
		return __LINE__;
	if (used != h->stats.live || cur != h->stats.current)
		return __LINE__;
	for (int s = 0; s < HEAP_SCOPES; s++)
		if (scope_cur[s] != h->stats.scope_current[s])
			return __LINE__;
	if (h->stats.allocs - h->stats.frees != h->stats.live)
		return __LINE__;

	size_t listed = 0;
	for (int fl = 0; fl < 64; fl++) {
		int fl_bit = (int)((h->fl_bitmap >> fl) & 1);
		if (fl >= HEAP_FL_COUNT) {
			if (fl_bit)
				return __LINE__;
			continue;
		}
		if (fl_bit != (h->sl_bitmap[fl] != 0))
			return __LINE__;
		for (int sl = 0; sl < 32; sl++) {
			int sl_bit = (int)((h->sl_bitmap[fl] >> sl) & 1);
			if (sl >= HEAP_SL_COUNT) {
				if (sl_bit)
					return __LINE__;
				continue;
			}
			const struct blk *n = h->free_lists[fl][sl];
			if (sl_bit != (n != NULL))
				return __LINE__;
			const struct blk *prev = NULL;
			for (; n; prev = n, n = n->x.f.next) {
				int f, s;
				if ((uintptr_t)n < lo || (uintptr_t)n >= end || ++listed > free_blocks)
					return __LINE__;
				mapping_insert(blk_size(n), &f, &s);
				if (!blk_free(n) || f != fl || s != sl || n->x.f.prev != prev)
					return __LINE__;
			}
		}
	}
	return listed == free_blocks ? 0 : __LINE__;
}
