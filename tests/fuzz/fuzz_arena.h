/* fuzz_arena.h: what every libFuzzer target here shares: the entry point's
 * prototype and the arena each input parses into.
 *
 * The arena is one heap block reserved on the first input and reset (not
 * freed) before every input, as faust reserves its arena once. Each target
 * picks its size: small enough that huge requests (teapot 128, subdivide 6)
 * fail the up-front memory checks fast instead of timing out. libFuzzer's
 * data is its own exact-size heap block, so ASan sees any read past the end.
 * Does not: free the block (the process ends with the run).
 */
#ifndef FAUST_FUZZ_ARENA_H
#define FAUST_FUZZ_ARENA_H

#include "arena.h"

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The target's arena, empty, of `size` bytes (the same size every call). */
static arena *
fuzz_arena(size_t size)
{
	static void *mem;
	static arena a;
	if (!mem)
		mem = malloc(size);
	if (!mem)
		abort(); /* the harness itself has no memory: stop loudly */
	arena_init(&a, "fuzz", mem, size);
	return &a;
}

#endif
