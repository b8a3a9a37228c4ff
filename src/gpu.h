/* gpu.h: the Vulkan instance, device and queue, and how failures are told.
 *
 * gpu_create() picks a device that runs one of faust's tracers (a GPU first,
 * lavapipe as fallback, or the one --device names), chooses the tracer
 * (gpu_options.tracer, or the auto rule), creates the device with the ray
 * tracing extensions only when the pipeline tracer may run, with every
 * host allocation going through VkAllocationCallbacks backed by the arena's
 * TLSF heap, and loads the extension entry points. With validation on, a
 * debug messenger counts every validation error; gpu_destroy() reports them
 * and faust then exits FAUST_EXIT_VALIDATION.
 * Does not: allocate device memory (gpumem.c) or create pipelines.
 * Lifetime: gpu_create ... gpu_destroy, once per process.
 */
#ifndef FAUST_GPU_H
#define FAUST_GPU_H

#include "arena.h"
#include "heap.h"

#include <stdbool.h>
#include <stdio.h>
#include <vulkan/vulkan.h>

/* Device-level entry points of extensions (not exported by the loader). */
#define GPU_DEVICE_FUNCS(X)                         \
	X(vkCreateAccelerationStructureKHR)         \
	X(vkDestroyAccelerationStructureKHR)        \
	X(vkGetAccelerationStructureBuildSizesKHR)  \
	X(vkGetAccelerationStructureDeviceAddressKHR) \
	X(vkCmdBuildAccelerationStructuresKHR)      \
	X(vkCreateRayTracingPipelinesKHR)           \
	X(vkGetRayTracingShaderGroupHandlesKHR)     \
	X(vkCmdTraceRaysKHR)

/* Which path tracer: the ray tracing pipeline (VK_KHR_ray_tracing_pipeline)
 * or the compute shader over faust's own BVH (Vulkan 1.2 compute and
 * storage buffers, no extension). auto: see gpu_auto_tracer. both: a device
 * with ray tracing on which either runs (faust bench --tracer both, tests). */
enum gpu_tracer { GPU_TRACER_AUTO = 0, GPU_TRACER_PIPELINE, GPU_TRACER_COMPUTE, GPU_TRACER_BOTH };

#define GPU_MAX_DEVICE_EXTS 12

struct gpu_options {
	const char *device; /* NULL/"auto", a name substring, or an index */
	uint32_t tracer;    /* enum gpu_tracer */
	bool validate;
	bool list_only;     /* faust devices: instance only, no device */
	bool display;       /* VK_KHR_display and friends where the loader has them (vk-display, auto) */
};

struct gpu {
	VkInstance instance;
	VkDebugUtilsMessengerEXT messenger;
	VkPhysicalDevice phys;
	VkDevice device;
	VkQueue queue;
	uint32_t queue_family;
	VkAllocationCallbacks alloc;
	heap *heap;
	bool validate;
	uint32_t validation_errors;
	uint32_t device_allocations; /* vkAllocateMemory calls (plan blocks, imports): flat after start */
	uint64_t driver_internal_bytes; /* reported by internal allocation notifications */

	VkPhysicalDeviceProperties props;
	VkPhysicalDeviceMemoryProperties mem_props;
	uint32_t tracer;        /* enum gpu_tracer: the one a render uses unless told (PIPELINE or COMPUTE) */
	bool has_rt;            /* ray tracing extensions and features enabled: the pipeline tracer can run */
	VkPipelineStageFlags trace_stages; /* shader stages that may trace: compute, and ray tracing with has_rt (barriers) */
	const char *enabled_exts[GPU_MAX_DEVICE_EXTS]; /* what vkCreateDevice got */
	uint32_t enabled_ext_count;
	VkPhysicalDeviceRayTracingPipelinePropertiesKHR rt_props; /* only with has_rt */
	VkPhysicalDeviceAccelerationStructurePropertiesKHR as_props;
	bool has_memory_budget;
	bool has_calibrated_timestamps;
	bool has_dmabuf_import; /* VK_KHR_external_memory_fd + VK_EXT_external_memory_dma_buf */
	PFN_vkGetMemoryFdPropertiesKHR vkGetMemoryFdPropertiesKHR; /* NULL without dma-buf import */
	/* instance: VK_KHR_surface + VK_KHR_display; direct mode + acquire DRM display */
	bool has_display;
	bool has_acquire_drm;   /* VK_EXT_direct_mode_display + VK_EXT_acquire_drm_display */
	bool has_swapchain;     /* device: VK_KHR_swapchain (only with has_display) */

#define X(fn) PFN_##fn fn;
	GPU_DEVICE_FUNCS(X)
#undef X
};

/* Reports a failed call ("vkCreateDevice(...) failed: VK_ERROR_... at
 * file:line") and returns the exit code for it. */
int gpu_fail(VkResult r, const char *call, const char *file, int line);
const char *gpu_result_name(VkResult r);

#define VK_CHECK(call)                                                       \
	do {                                                                 \
		VkResult vk_check_r_ = (call);                               \
		if (vk_check_r_ != VK_SUCCESS)                               \
			return gpu_fail(vk_check_r_, #call, __FILE__, __LINE__); \
	} while (0)

/* Instance (and messenger), device selection, device: three init steps
 * (err_init_step). driver_heap: the TLSF heap for the driver's host
 * allocations. On a failure, call gpu_destroy all the same. */
int gpu_create(struct gpu *g, heap *driver_heap, const struct gpu_options *o);
/* Waits for the device to go idle, destroys it, then the messenger and the
 * instance; takes a partly made gpu. Returns 0, or FAUST_EXIT_VALIDATION
 * when the validation layer reported errors. */
int gpu_destroy(struct gpu *g);
/* --tracer auto: compute on CPU devices (lavapipe: faster there, measured in
 * the README) and where there are no ray tracing pipelines, else pipeline. */
uint32_t gpu_auto_tracer(VkPhysicalDeviceType type, bool has_pipeline);
/* faust devices: every device and the tracers it can run (why not, if none). */
int gpu_list_devices(FILE *out, heap *driver_heap);
/* First memory type in type_bits with all of want (then prefer all of
 * prefer too). UINT32_MAX if none. */
uint32_t gpu_memory_type(const struct gpu *g, uint32_t type_bits, VkMemoryPropertyFlags want,
			 VkMemoryPropertyFlags prefer);
/* One-shot command buffer on the queue, waited for (uploads, AS builds). */
int gpu_begin_once(struct gpu *g, VkCommandPool pool, VkCommandBuffer *cmd);
int gpu_end_once(struct gpu *g, VkCommandPool pool, VkCommandBuffer cmd);
/* Names an object for validation messages and tools. */
void gpu_name(struct gpu *g, VkObjectType type, uint64_t handle, const char *name);

#endif
