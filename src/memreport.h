/* memreport.h: what faust's memory plan needs, device and host, in numbers.
 *
 * `faust memreport` runs the renderer's plan step alone (renderer_plan_only:
 * buffers and images are created and their requirements queried, nothing is
 * allocated) and reports, per memory type and heap, per resource and per
 * pass, what the blocks would hold, next to the host arena and driver heap
 * use and the device budget. `--sizes` repeats the plan for several
 * resolutions and prints a table of totals; `--svg` draws bytes per pass.
 * `faust render --memory-report` prints the same report from the allocated
 * blocks after rendering. The host part says what the arena needs and the
 * size --arena-mib plan gives it (mem.h), and how it is used.
 * Does not: allocate device memory, or decide anything: the budget check that
 * refuses a plan lives in gpumem_allocate().
 * Lifetime: a struct memreport points into the arena it was collected with
 * and copies what it needs from the gpumem, so it outlives the plan.
 */
#ifndef FAUST_MEMREPORT_H
#define FAUST_MEMREPORT_H

#include "gpumem.h"
#include "mem.h"
#include "renderer.h"
#include "scene.h"

#include <stdio.h>

#define MEMREPORT_MAX_SIZES 32

/* One resolution's totals: what --sizes and the SVG bars show. */
struct memreport_total {
	uint32_t width, height;
	VkDeviceSize blocks;                     /* sum of block sizes: what is allocated */
	VkDeviceSize used;                       /* sum of resource sizes */
	VkDeviceSize peak;                       /* sum over blocks of the most bytes live in one step */
	VkDeviceSize pass_bytes[GPUMEM_PASS_COUNT];
	uint32_t pass_count[GPUMEM_PASS_COUNT];
	VkDeviceSize step_bytes[GPUMEM_STEP_COUNT]; /* resource bytes live in each step (the peak's parts) */
	uint32_t resources;
	/* images' bytes over their texels (the driver's row, tile and page
	 * alignment; 0 on lavapipe): in used, by pass, by step, and in blocks
	 * (the busiest step's) */
	VkDeviceSize padding, block_padding;
	VkDeviceSize pass_padding[GPUMEM_PASS_COUNT];
	VkDeviceSize step_padding[GPUMEM_STEP_COUNT];
};

struct memreport_type {
	uint32_t type, heap;
	VkMemoryPropertyFlags flags;
	uint32_t blocks;                         /* 0 or 1: one block per used type */
	uint32_t resources;
	VkDeviceSize size, used, peak, smallest, largest;
	VkDeviceSize lost;                       /* size - peak: alignment and packing */
};

struct memreport_heap {
	uint32_t heap;
	VkMemoryHeapFlags flags;
	VkDeviceSize size;
	VkDeviceSize planned;                    /* bytes of blocks in this heap */
	bool has_budget;                         /* VK_EXT_memory_budget */
	VkDeviceSize budget, usage;
};

struct memreport_res {
	char name[GPUMEM_NAME_MAX];
	uint32_t pass;
	bool is_image;
	VkFormat format;
	uint32_t width, height;
	VkDeviceSize bytes;                      /* requirements' size */
	VkDeviceSize alignment;
	VkDeviceSize offset;                     /* in its type's block */
	uint32_t type;
	bool frames;                             /* lives across frames */
	uint32_t first, last;                    /* steps, when !frames */
	bool shared;
	const char *why;                         /* images: why the format (string literal) */
	const char *trade;                       /* a speed trade (gpumem_optional): what it buys; NULL: required */
	bool dropped;                            /* that trade left out: the plan with it is over the budget */
};

/* What a board integrator sizes from: the plan at W x H and at 2W x 2H,
 * less each one's image padding, the difference per pixel and what is left
 * at zero pixels; blocks at a size = fixed + pixels x plan_per_pixel + that
 * size's block padding. */
struct memreport_scaling {
	double plan_per_pixel;                   /* block bytes per pixel (the plan, sharing included) */
	double fixed;                            /* block bytes at zero pixels */
	double sum_per_pixel;                    /* resource bytes per pixel, before sharing */
	double pass_per_pixel[GPUMEM_PASS_COUNT];
	double step_per_pixel[GPUMEM_STEP_COUNT]; /* live in each step: where the plan B/px comes from */
	double padding, block_padding;           /* this plan's image padding: all, in the blocks */
};

struct memreport {
	const char *source;                      /* "plan" or "allocated" */
	const char *scene;
	char device[VK_MAX_PHYSICAL_DEVICE_NAME_SIZE];
	uint32_t width, height;
	struct memreport_type types[VK_MAX_MEMORY_TYPES];
	uint32_t type_count;                     /* types with a block */
	struct memreport_heap heaps[VK_MAX_MEMORY_HEAPS];
	uint32_t heap_count;
	struct memreport_res *res;
	uint32_t res_count;
	uint32_t dropped;                        /* speed trades left out (not in the totals) */
	struct memreport_total total;
	bool has_scaling;
	struct memreport_scaling scaling;
	VkDeviceSize budget;                     /* 0: none */
	/* host (memreport_collect_host) */
	bool host_plan;                          /* --arena-mib plan */
	bool host_fitted;                        /* mem_fit done: the parts are the plan's size */
	size_t reservation;                      /* bytes mapped at start: N MiB, or plan mode's ceiling */
	size_t capacity;                         /* what the parts may use now */
	struct mem_plan need;                    /* what they need now (mem_need) */
	size_t plan_size;                        /* what --arena-mib plan gives that need */
	size_t permanent_cap, permanent_used, permanent_peak;
	size_t frame_cap, frame_peak;
	struct heap_stats driver;
};

struct memreport_options {
	bool json;
	const char *sizes;                       /* "WxH,WxH,...", or NULL */
	const char *svg;                         /* path, or NULL */
};

/* Fills rep from a laid-out (or allocated) plan; res is copied into a. */
void memreport_collect(struct memreport *rep, arena *a, const struct gpumem *m, const struct mem *mem,
		       const char *source, const char *scene, uint32_t width, uint32_t height,
		       VkDeviceSize budget);
/* rep's host part from mem now; frame_need: the renderer's per-frame
 * scratch (renderer_frame_scratch; memreport_collect passes 0). */
void memreport_collect_host(struct memreport *rep, const struct mem *mem, size_t frame_need);
/* Totals of a laid-out plan. */
void memreport_totals(const struct gpumem *m, uint32_t width, uint32_t height, struct memreport_total *t);
/* rep->scaling from a second plan of the same options at 2W x 2H (plan only). */
int memreport_scale(struct memreport *rep, struct gpu *g, struct mem *m, const struct scene *s,
		    const struct render_options *o);
bool memreport_over(const struct memreport *rep);
void memreport_print(FILE *out, const struct memreport *rep);
/* sizes may be NULL (n = 0). */
void memreport_print_json(FILE *out, const struct memreport *rep, const struct memreport_total *sizes,
			  uint32_t n);
void memreport_print_sizes(FILE *out, const struct memreport_total *sizes, uint32_t n, VkDeviceSize budget);
/* Horizontal stacked bars of bytes per pass, one per total. */
int memreport_write_svg(const char *path, const struct memreport_total *t, uint32_t n, VkDeviceSize budget);
/* Parses "WxH,WxH"; returns 0 or FAUST_EXIT_USAGE after printing why. */
int memreport_parse_sizes(const char *list, struct memreport_total *out, uint32_t cap, uint32_t *n);

/* `faust memreport`: plan, report, exit FAUST_EXIT_MEMORY when the --size
 * plan is over the budget (the --sizes rows only say OK/OVER). */
int memreport_command(struct gpu *g, struct mem *m, const struct scene *s, const struct render_options *o,
		      const struct memreport_options *mo);
/* `faust render --memory-report`: the report of the allocated plan, in two
 * steps: collected and scaled (a second plan) right after renderer_create,
 * before mem_fit sizes the arena; printed after rendering, with the host
 * figures of then. */
int memreport_renderer_prepare(struct memreport *rep, struct renderer *r);
int memreport_renderer_print(FILE *out, struct memreport *rep, const struct renderer *r, bool json);

const char *memreport_format_name(VkFormat f);
/* Bytes per texel of the formats faust uses (0: not in the list). */
uint32_t memreport_format_bytes(VkFormat f);
/* An image's bytes over its texels (the driver's padding); 0 for buffers
 * and formats not in the list. */
VkDeviceSize memreport_padding(bool is_image, VkFormat format, uint32_t width, uint32_t height, VkDeviceSize bytes);
/* VkSystemAllocationScope names, and "other" for HEAP_SCOPE_OTHER. */
const char *memreport_scope_name(uint32_t scope);

#endif
