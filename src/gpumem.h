/* gpumem.h: device memory from a plan made before anything is allocated.
 *
 * Passes first declare every buffer and image they need (gpumem_buffer,
 * gpumem_image: the Vulkan objects are created and their requirements
 * queried, nothing is allocated). gpumem_allocate() then lays them out, one
 * VkDeviceMemory block per memory type, each resource at its alignment (and
 * bufferImageGranularity between buffers and images), checks the total
 * against the budget, allocates the blocks, binds, maps host-visible blocks
 * once and creates image views. Nothing is allocated after that: a resize or
 * a swapchain recreation reuses what the plan reserved.
 * Lifetimes (gpumem_use): each resource names the steps of a frame that
 * write and read it and whether its contents live across frames. Resources
 * that live across frames (and undeclared ones) get memory of their own;
 * the others live from their first to their last step of a frame, and the
 * layout puts resources whose step ranges do not overlap at the same offset
 * (first-fit decreasing interval packing inside each type's one block).
 * Memory that changes hands is handed over in gpumem_acquire(): the new
 * owner's images go from UNDEFINED to GENERAL after everything before.
 * Speed trades (gpumem_optional): a resource that buys speed with memory
 * is planned only where the plan with it stays within the budget; without
 * it, it is dropped (never allocated or bound, `dropped`), and its owner
 * takes the other path (svgf's geometry copy).
 * Does not: decide formats (each pass does, gpumem_image's why says why).
 * Lifetime: gpumem_init, declare..., gpumem_allocate, use, gpumem_finish.
 */
#ifndef FAUST_GPUMEM_H
#define FAUST_GPUMEM_H

#include "gpu.h"

#define GPUMEM_NAME_MAX 40

/* Who owns a resource; the memory report subtotals by this. */
#define GPUMEM_PASS_LIST(X)                       \
	X(GEOMETRY, "geometry")                   \
	X(ACCEL, "acceleration structures")       \
	X(SCRATCH, "scratch")                     \
	X(PT, "path tracer")                      \
	X(GBUFFER, "G-buffer")                    \
	X(GRADIENT, "temporal gradients")         \
	X(TEMPORAL, "temporal history")           \
	X(ATROUS, "a-trous")                      \
	X(TAA, "TAA history")                     \
	X(OUTPUT, "output")                       \
	X(PRESENT, "present")                     \
	X(UNIFORM, "uniforms/staging")

enum gpumem_pass {
#define X(id, text) GPUMEM_PASS_##id,
	GPUMEM_PASS_LIST(X)
#undef X
	GPUMEM_PASS_COUNT
};

/* The steps of a frame in recording order, after the one-time uploads
 * (the geometry's, then the acceleration structures' and the BVH's: two
 * submissions, so their staging buffers may share memory).
 * OUTPUT is the readback copy or the present scale after the frame. */
#define GPUMEM_STEP_LIST(X)           \
	X(GEOMETRY, "geometry")       \
	X(UPLOAD, "upload")           \
	X(TLAS, "tlas")               \
	X(GBUFFER, "gbuffer")         \
	X(GRADPROJ, "gradproj")       \
	X(TRACE, "trace")             \
	X(GRADIENT, "gradient")       \
	X(TEMPORAL, "temporal")       \
	X(VARIANCE, "variance")       \
	X(ATROUS, "a-trous")          \
	X(REMODULATE, "remodulate")   \
	X(TAA, "taa")                 \
	X(RESOLVE, "resolve")         \
	X(OUTPUT, "output")

enum gpumem_step {
#define X(id, text) GPUMEM_STEP_##id,
	GPUMEM_STEP_LIST(X)
#undef X
	GPUMEM_STEP_COUNT
};

/* step masks for gpumem_use */
enum {
#define X(id, text) GPUMEM_AT_##id = 1u << GPUMEM_STEP_##id,
	GPUMEM_STEP_LIST(X)
#undef X
};

struct gpumem_res {
	char name[GPUMEM_NAME_MAX];
	uint32_t pass;
	bool is_image;
	VkBuffer buffer;
	VkImage image;
	VkImageView view;
	VkFormat format;
	uint32_t width, height;
	VkDeviceSize size;          /* buffers: requested size */
	VkMemoryRequirements req;
	VkMemoryPropertyFlags want, prefer;
	uint32_t type;              /* memory type index */
	VkDeviceSize offset;        /* in its type's block */
	void *map;                  /* host pointer if the block is host-visible */
	VkDeviceAddress address;    /* buffers with SHADER_DEVICE_ADDRESS usage */
	VkBufferUsageFlags usage;
	const char *why;            /* images: why this format (memreport) */
	/* >>lifetime (gpumem_use) */
	uint32_t writes, reads;     /* GPUMEM_AT_* masks; 0, 0: undeclared */
	bool frames;                /* lives across frames: memory of its own */
	uint32_t first, last;       /* steps, when !frames */
	uint32_t enter;             /* the first step of a frame it is used in (gpumem_acquire) */
	bool shared;                /* layout: shares memory with another resource */
	const char *trade;          /* gpumem_optional: what it buys (memreport); NULL: required */
	bool dropped;               /* layout: an optional resource left out (over the budget) */
};

struct gpumem_block {
	uint32_t type;
	VkDeviceSize size;   /* bytes allocated */
	VkDeviceSize used;   /* bytes of resources (size - used = alignment loss) */
	uint32_t resources;
	VkDeviceSize smallest, largest;
	VkDeviceSize peak;   /* most bytes of resources live in one step */
	VkDeviceMemory memory;
	void *map;
};

struct gpumem {
	struct gpu *g;
	struct gpumem_res *res;
	uint32_t *order;     /* layout scratch, cap entries */
	uint32_t count, cap;
	struct gpumem_block blocks[VK_MAX_MEMORY_TYPES];
	uint32_t block_count;
	VkDeviceSize budget;  /* 0: none; else refuse a plan above it */
	bool no_sharing;      /* images are read back after the frame (tests, --dump): gpumem_use keeps them */
	bool drop_optional;   /* leave every optional resource out, whatever the budget */
	bool allocated;
};

const char *gpumem_pass_name(uint32_t pass);
const char *gpumem_step_name(uint32_t step);
void gpumem_init(struct gpumem *m, struct gpu *g, arena *a, uint32_t max_resources);
/* Declares a buffer. want: required memory properties; prefer: nice to have. */
int gpumem_buffer(struct gpumem *m, const char *name, uint32_t pass, VkDeviceSize size,
		  VkBufferUsageFlags usage, VkMemoryPropertyFlags want, VkMemoryPropertyFlags prefer,
		  uint32_t *id);
/* Declares a 2D, single-mip, optimal-tiling image: device-local memory
 * preferred, not required (any type the image allows serves otherwise). */
int gpumem_image(struct gpumem *m, const char *name, uint32_t pass, VkFormat format, uint32_t w,
		 uint32_t h, VkImageUsageFlags usage, uint32_t *id);
/* Why image id has its format: what it must hold (a string literal; memreport shows it). */
void gpumem_why(struct gpumem *m, uint32_t id, const char *why);
/* Declares when id is used: GPUMEM_AT_* masks of the steps that write and
 * read it; across: its contents live from one frame to the next (or from
 * the upload on). Undeclared resources live across frames, and so does
 * every resource while no_sharing is set. */
void gpumem_use(struct gpumem *m, uint32_t id, uint32_t writes, uint32_t reads, bool across);
/* Makes id a speed trade (trade: what it buys, a string literal): the
 * layout leaves it out where the plan with it is over the budget (or
 * drop_optional is set); check `dropped` after gpumem_allocate. */
void gpumem_optional(struct gpumem *m, uint32_t id, const char *trade);
/* Do resources a and b ever hold live data in the same step? */
bool gpumem_overlap(const struct gpumem_res *a, const struct gpumem_res *b);
/* Records the hand-over of shared memory to the resources first used in
 * step: one barrier after all earlier work, images UNDEFINED -> GENERAL
 * (depth images are the render pass's). No-op when nothing changes hands. */
void gpumem_acquire(struct gpumem *m, VkCommandBuffer cmd, uint32_t step);
/* Lays out, checks the budget, allocates, binds, maps, makes views. */
int gpumem_allocate(struct gpumem *m);
/* Layout only (no allocation): fills blocks[] sizes and decides the
 * optional resources; memreport uses it. */
void gpumem_layout(struct gpumem *m);
void gpumem_finish(struct gpumem *m);

static inline struct gpumem_res *
gpumem_get(struct gpumem *m, uint32_t id)
{
	return &m->res[id];
}

#endif
