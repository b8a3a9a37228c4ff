/* heap.h: a bounded TLSF heap (Masmano et al. 2004) inside the arena.
 *
 * It serves the allocations that need free and realloc: the Vulkan driver's
 * host allocations through VkAllocationCallbacks (gpu.c) and libpng's
 * (image.c). alloc and free are O(1): two-level segregated free lists with
 * bitmaps, immediate coalescing with physical neighbours.
 *
 * The heap never grows; exhaustion returns NULL (the driver then returns
 * VK_ERROR_OUT_OF_HOST_MEMORY, which faust reports with the heap's numbers).
 * Counters are kept per VkSystemAllocationScope (0..4) plus HEAP_SCOPE_OTHER.
 */
#ifndef FAUST_HEAP_H
#define FAUST_HEAP_H

#include <stddef.h>
#include <stdint.h>

#define HEAP_SCOPES 6       /* VkSystemAllocationScope 0..4, plus ours */
#define HEAP_SCOPE_OTHER 5  /* allocations that are not the driver's (libpng) */
#define HEAP_FL_COUNT 40    /* first-level classes: sizes up to 2^40 */
#define HEAP_SL_LOG2 4      /* 16 second-level lists per class */
#define HEAP_SL_COUNT (1 << HEAP_SL_LOG2)

struct heap_stats {
	size_t capacity;      /* bytes usable for blocks */
	size_t current;       /* bytes handed out now (requested sizes) */
	size_t peak;          /* highest current */
	size_t live;          /* allocations outstanding */
	uint64_t allocs;      /* alloc calls that succeeded (realloc counts) */
	uint64_t frees;
	uint64_t failures;    /* alloc calls that returned NULL */
	size_t scope_current[HEAP_SCOPES];
	size_t scope_peak[HEAP_SCOPES];
	uint64_t scope_allocs[HEAP_SCOPES];
};

typedef struct heap {
	uint8_t *base;
	size_t size;
	uint64_t fl_bitmap;   /* bit f: some list in class f is non-empty */
	uint32_t sl_bitmap[HEAP_FL_COUNT];
	void *free_lists[HEAP_FL_COUNT][HEAP_SL_COUNT];
	struct heap_stats stats;
	uint32_t search_lists; /* free lists inspected by the last alloc (tests: O(1) bound) */
} heap;

/* Lays the heap over size bytes at mem (the heap does not own them).
 * Returns 0, or -1 if size is too small to hold one block. */
int heap_init(heap *h, void *mem, size_t size);
/* Gives back the end of the heap beyond size bytes from its base: the last
 * block, if free, is cut short; used blocks are never cut, so the result
 * (the heap's new size from its base) can be larger than size. Never grows. */
size_t heap_shrink(heap *h, size_t size);
/* align: a power of two (any size; 16 is the minimum given). NULL when full
 * or when size is 0. scope: 0..HEAP_SCOPES-1. */
void *heap_alloc(heap *h, size_t size, size_t align, int scope);
/* realloc(NULL, ...) allocates; size 0 frees and returns NULL. Keeps the
 * block's original scope. Contents preserved up to min(old, new) size. */
void *heap_realloc(heap *h, void *p, size_t size, size_t align, int scope);
/* free(NULL) does nothing. */
void heap_free(heap *h, void *p);
/* Requested size of a live block. */
size_t heap_block_size(const heap *h, const void *p);
/* Walks every block and checks the invariants (sizes add up, no two free
 * neighbours, free lists match bitmaps). Returns 0 if consistent. Tests only. */
int heap_check(const heap *h);

#endif
