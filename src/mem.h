/* mem.h: the one host memory reservation, and how it is divided.
 *
 * mem_init() maps one anonymous block (the only time faust asks the system
 * for memory) and lays out in it:
 *   permanent  arena: scene, meshes, plans, tables; lives until exit
 *   frame      arena: per-frame scratch, reset at the start of every frame
 *   driver     TLSF heap: the Vulkan driver's host allocations (through
 *              VkAllocationCallbacks) and libpng's
 * Two sizes:
 *   --arena-mib N     N MiB, split 7/16, 1/16, 1/2; fixed for the run.
 *   --arena-mib plan  (the default) address space for a ceiling (the
 *              machine's memory, MAP_NORESERVE: untouched pages cost
 *              nothing) in the same shares, so that start-up (the driver's
 *              instance and device, the scene, the plan) can be measured;
 *              then mem_fit() sets each part to what the plan needs plus
 *              MEM_MARGIN_PCT and MEM_FLOOR_MIB, and unmaps the rest. From
 *              then on the run has the plan's size and no more.
 * Does not: grow. A too-small part ends in a message naming the part that
 * ran out and the option that sets it.
 */
#ifndef FAUST_MEM_H
#define FAUST_MEM_H

#include "arena.h"
#include "heap.h"

#include <stdbool.h>

#define MEM_PLAN 0              /* --arena-mib plan: sized by mem_fit */
#define MEM_MIN_MIB 1           /* the smallest reservation split into its three parts */
#define MEM_FRAME_SHARE 16      /* 1/16 of the total for per-frame scratch */
#define MEM_DRIVER_SHARE 2      /* 1/2 for the driver heap */
#define MEM_MARGIN_PCT 25       /* room over what was measured or planned */
#define MEM_FLOOR_MIB 1         /* and at least this: a frame's driver allocations, libpng's */
#define MEM_CEILING_MIN_MIB 64  /* plan mode halves a refused ceiling down to this */

/* Bytes each part needs (measured or planned), before the margin. */
struct mem_plan {
	size_t permanent, frame, driver;
};

struct mem {
	void *base;
	size_t size;            /* bytes mapped at start: N MiB, or plan mode's ceiling */
	bool plan;              /* --arena-mib plan */
	bool fitted;            /* mem_fit has set the parts to the plan's size */
	size_t permanent_max, frame_max, driver_max; /* each part's bytes of the mapping */
	arena permanent;
	arena frame;
	heap driver;
};

/* Reserves mib MiB (MEM_PLAN: a ceiling) and lays out the parts. */
int mem_init(struct mem *m, size_t mib);
/* What the parts need now: the permanent arena's peak plus extra bytes the
 * command will still push, the frame arena's peak or frame_need (the
 * renderer's per-frame scratch) if larger, the driver heap's peak. */
void mem_need(const struct mem *m, size_t frame_need, size_t extra, struct mem_plan *need);
/* A part's size for need bytes: + MEM_MARGIN_PCT + MEM_FLOOR_MIB, whole pages. */
size_t mem_part_size(size_t need);
/* The size plan mode gives need: the three parts' sizes. */
size_t mem_plan_size(const struct mem_plan *need);
/* Plan mode, once, when a command is set up (its renderers made): each
 * part's capacity becomes mem_part_size of mem_need(m, frame_need, extra)
 * (never below what it holds), the rest of the ceiling is unmapped, and the
 * pages between a part's use and its capacity are given back
 * (MADV_DONTNEED). Nothing with --arena-mib N. */
void mem_fit(struct mem *m, size_t frame_need, size_t extra);
/* Bytes the parts may use now (their capacities): the arena's size. */
size_t mem_capacity(const struct mem *m);
/* The smallest --arena-mib N (MiB) whose parts hold these peaks (bytes) with
 * MEM_MARGIN_PCT of room. */
size_t mem_mib_for(size_t permanent, size_t frame, size_t driver);
void mem_finish(struct mem *m);

#endif
