/* arena.h: bump allocation from memory reserved once at start.
 *
 * faust reserves one block at start (mem.c) and carves it into arenas and the
 * driver heap (heap.h). An arena only grows until it is reset or a temp scope
 * ends; it never asks the system for more (raddebugger's ArenaFlag_NoChain).
 *
 * Exhaustion: arena_push() is FATAL. It prints which arena ran out, at which
 * file:line, how much was needed and left, and the option that raises it
 * (--arena-mib), then exits with FAUST_EXIT_MEMORY. Code that handles
 * untrusted sizes (mesh headers) uses arena_try_push(), which returns NULL,
 * and reports an input error instead.
 *
 * Pushed memory is always zeroed. Debug and test builds (FAUST_POISON) fill
 * memory not yet pushed, and memory that a reset or a temp scope pops, with
 * 0xA5, so reads of stale data show up.
 */
#ifndef FAUST_ARENA_H
#define FAUST_ARENA_H

#include <stddef.h>
#include <stdint.h>

typedef struct arena {
	uint8_t *base;
	size_t cap;
	size_t pos;
	size_t peak;
	const char *name; /* "permanent", "frame": named in exhaustion messages */
} arena;

typedef struct arena_temp {
	arena *a;
	size_t pos;
} arena_temp;

/* Uses cap bytes at mem; the arena does not own them. */
void arena_init(arena *a, const char *name, void *mem, size_t cap);
/* Same over fresh anonymous pages (mem.c's reservation for --arena-mib plan):
 * they read as zero and are not poisoned, which would touch every page. */
void arena_init_untouched(arena *a, const char *name, void *mem, size_t cap);
/* Lowers or raises the capacity (never below pos) within the bytes at base
 * that the caller owns; returns the new capacity. */
size_t arena_limit(arena *a, size_t cap);
/* count elements of elem bytes each, aligned to align (a power of two).
 * Returns NULL if they do not fit or count*elem overflows. Memory is zeroed. */
void *arena_try_push(arena *a, size_t elem, size_t count, size_t align);
/* Same, but exhaustion is fatal (see above). */
void *arena_push_at(arena *a, size_t elem, size_t count, size_t align, const char *file,
		    int line);
#define arena_push(a, T, n)                                                  \
	((T *)arena_push_at((a), sizeof(T), (size_t)(n), _Alignof(T), __FILE__, __LINE__))
/* Copy of a NUL-terminated string. */
char *arena_strdup_at(arena *a, const char *s, size_t len, const char *file, int line);
#define arena_strndup(a, s, n) arena_strdup_at((a), (s), (n), __FILE__, __LINE__)

/* Free everything pushed since init; peak is kept. */
void arena_reset(arena *a);
/* Scoped scratch: everything pushed between begin and end is released. */
arena_temp arena_temp_begin(arena *a);
void arena_temp_end(arena_temp t);

static inline size_t
arena_left(const arena *a)
{
	return a->cap - a->pos;
}

#endif
