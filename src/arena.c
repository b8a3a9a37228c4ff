/* arena.c: bump allocator over memory reserved once (see arena.h). */
#include "arena.h"

#include "err.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef FAUST_POISON
#define POISON_BYTE 0xA5
static void
poison(void *p, size_t n)
{
	memset(p, POISON_BYTE, n);
}
#else
static void
poison(void *p, size_t n)
{
	(void)p;
	(void)n;
}
#endif

void
arena_init_untouched(arena *a, const char *name, void *mem, size_t cap)
{
	a->base = mem;
	a->cap = cap;
	a->pos = 0;
	a->peak = 0;
	a->name = name;
}

void
arena_init(arena *a, const char *name, void *mem, size_t cap)
{
	arena_init_untouched(a, name, mem, cap);
	poison(mem, cap);
}

size_t
arena_limit(arena *a, size_t cap)
{
	a->cap = cap > a->pos ? cap : a->pos;
	return a->cap;
}

void *
arena_try_push(arena *a, size_t elem, size_t count, size_t align)
{
	if (align == 0 || (align & (align - 1)) != 0)
		return NULL;
	if (elem != 0 && count > SIZE_MAX / elem)
		return NULL;
	size_t size = elem * count;
	uintptr_t at = (uintptr_t)a->base + a->pos;
	size_t pad = (size_t)((align - (at & (align - 1))) & (align - 1));
	if (pad > a->cap - a->pos || size > a->cap - a->pos - pad)
		return NULL;
	uint8_t *p = a->base + a->pos + pad;
	a->pos += pad + size;
	if (a->pos > a->peak)
		a->peak = a->pos;
	memset(p, 0, size);
	return p;
}

void *
arena_push_at(arena *a, size_t elem, size_t count, size_t align, const char *file, int line)
{
	void *p = arena_try_push(a, elem, count, align);
	if (p == NULL) {
		double need = (double)elem * (double)count;
		err_fail(FAUST_EXIT_MEMORY,
			 "arena '%s' exhausted at %s:%d: needed %.0f bytes, %zu of %zu left; "
			 "raise it with --arena-mib",
			 a->name, file, line, need, arena_left(a), a->cap);
		exit(FAUST_EXIT_MEMORY);
	}
	return p;
}

char *
arena_strdup_at(arena *a, const char *s, size_t len, const char *file, int line)
{
	char *d = arena_push_at(a, 1, len + 1, 1, file, line);
	memcpy(d, s, len);
	d[len] = '\0';
	return d;
}

void
arena_reset(arena *a)
{
	poison(a->base, a->pos);
	a->pos = 0;
}

arena_temp
arena_temp_begin(arena *a)
{
	arena_temp t = {a, a->pos};
	return t;
}

void
arena_temp_end(arena_temp t)
{
	poison(t.a->base + t.pos, t.a->pos - t.pos);
	t.a->pos = t.pos;
}
