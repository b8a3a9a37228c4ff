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
};

struct gpumem_block {
	uint32_t type;
	VkDeviceSize size;   /* bytes allocated */
	VkDeviceSize used;   /* bytes of resources (size - used = alignment loss) */
	uint32_t resources;
	VkDeviceSize smallest, largest;
	VkDeviceMemory memory;
	void *map;
};

struct gpumem {
	struct gpu *g;
	struct gpumem_res *res;
	uint32_t count, cap;
	struct gpumem_block blocks[VK_MAX_MEMORY_TYPES];
	uint32_t block_count;
	VkDeviceSize budget;  /* 0: none; else refuse a plan above it */
	bool allocated;
};

const char *gpumem_pass_name(uint32_t pass);
void gpumem_init(struct gpumem *m, struct gpu *g, arena *a, uint32_t max_resources);
/* Declares a buffer. want: required memory properties; prefer: nice to have. */
int gpumem_buffer(struct gpumem *m, const char *name, uint32_t pass, VkDeviceSize size,
		  VkBufferUsageFlags usage, VkMemoryPropertyFlags want, VkMemoryPropertyFlags prefer,
		  uint32_t *id);
/* Declares a 2D, single-mip, optimal-tiling image: device-local memory
 * preferred, not required (any type the image allows serves otherwise). */
int gpumem_image(struct gpumem *m, const char *name, uint32_t pass, VkFormat format, uint32_t w,
		 uint32_t h, VkImageUsageFlags usage, uint32_t *id);
/* Lays out, checks the budget, allocates, binds, maps, makes views. */
int gpumem_allocate(struct gpumem *m);
/* Layout only (no allocation): fills blocks[] sizes; memreport uses it. */
void gpumem_layout(struct gpumem *m);
void gpumem_finish(struct gpumem *m);

static inline struct gpumem_res *
gpumem_get(struct gpumem *m, uint32_t id)
{
	return &m->res[id];
}

#endif
