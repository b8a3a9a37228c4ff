/* mem.h: the one host memory reservation, and how it is divided.
 *
 * mem_init() maps one anonymous block of --arena-mib MiB (the only time faust
 * asks the system for memory) and lays out in it:
 *   permanent  arena: scene, meshes, plans, tables; lives until exit
 *   frame      arena: per-frame scratch, reset at the start of every frame
 *   driver     TLSF heap: the Vulkan driver's host allocations (through
 *              VkAllocationCallbacks) and libpng's
 * Does not: grow. A too-small reservation ends in a message naming the part
 * that ran out and the option that raises it.
 */
#ifndef FAUST_MEM_H
#define FAUST_MEM_H

#include "arena.h"
#include "heap.h"

#define MEM_DEFAULT_MIB 512     /* lavapipe's pipelines for the showcase fit with room */
#define MEM_MIN_MIB 1           /* the smallest reservation split into its three parts */
#define MEM_FRAME_SHARE 16      /* 1/16 of the total for per-frame scratch */
#define MEM_DRIVER_SHARE 2      /* 1/2 for the driver heap */
#define MEM_MARGIN_PCT 25       /* mem_mib_for's room over what was measured */

struct mem {
	void *base;
	size_t size;
	arena permanent;
	arena frame;
	heap driver;
};

/* Reserves mib MiB and lays out the parts. */
int mem_init(struct mem *m, size_t mib);
/* The smallest reservation (MiB) whose parts hold these peaks (bytes) with
 * MEM_MARGIN_PCT of room: what --arena-mib a run that measured them needs. */
size_t mem_mib_for(size_t permanent, size_t frame, size_t driver);
void mem_finish(struct mem *m);

#endif
