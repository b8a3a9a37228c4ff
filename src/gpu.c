/* gpu.c: instance, device selection, device, allocation callbacks, and
 * failure reporting (see gpu.h). */
#include "gpu.h"

#include "err.h"

#include <ctype.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

/* the last request the driver heap refused, for messages */
static size_t failed_size, failed_align;

/* >>results */
const char *
gpu_result_name(VkResult r)
{
	switch (r) {
#define R(x) case x: return #x;
	R(VK_SUCCESS) R(VK_NOT_READY) R(VK_TIMEOUT) R(VK_EVENT_SET) R(VK_EVENT_RESET)
	R(VK_INCOMPLETE) R(VK_ERROR_OUT_OF_HOST_MEMORY) R(VK_ERROR_OUT_OF_DEVICE_MEMORY)
	R(VK_ERROR_INITIALIZATION_FAILED) R(VK_ERROR_DEVICE_LOST) R(VK_ERROR_MEMORY_MAP_FAILED)
	R(VK_ERROR_LAYER_NOT_PRESENT) R(VK_ERROR_EXTENSION_NOT_PRESENT)
	R(VK_ERROR_FEATURE_NOT_PRESENT) R(VK_ERROR_INCOMPATIBLE_DRIVER) R(VK_ERROR_TOO_MANY_OBJECTS)
	R(VK_ERROR_FORMAT_NOT_SUPPORTED) R(VK_ERROR_FRAGMENTED_POOL) R(VK_ERROR_UNKNOWN)
	R(VK_ERROR_OUT_OF_POOL_MEMORY) R(VK_ERROR_INVALID_EXTERNAL_HANDLE) R(VK_ERROR_FRAGMENTATION)
	R(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS) R(VK_ERROR_SURFACE_LOST_KHR)
	R(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR) R(VK_SUBOPTIMAL_KHR) R(VK_ERROR_OUT_OF_DATE_KHR)
	R(VK_ERROR_INCOMPATIBLE_DISPLAY_KHR) R(VK_ERROR_VALIDATION_FAILED_EXT)
	R(VK_THREAD_IDLE_KHR) R(VK_THREAD_DONE_KHR) R(VK_OPERATION_DEFERRED_KHR)
	R(VK_OPERATION_NOT_DEFERRED_KHR) R(VK_PIPELINE_COMPILE_REQUIRED)
#undef R
	default: return "VK_RESULT_UNKNOWN";
	}
}

int
gpu_fail(VkResult r, const char *call, const char *file, int line)
{
	const char *paren = strchr(call, '(');
	int name_len = paren ? (int)(paren - call) : (int)strlen(call);
	int code = FAUST_EXIT_VULKAN;
	if (r == VK_ERROR_OUT_OF_HOST_MEMORY || r == VK_ERROR_OUT_OF_DEVICE_MEMORY)
		code = FAUST_EXIT_MEMORY;
	char why[160] = "";
	if (r == VK_ERROR_OUT_OF_HOST_MEMORY && failed_size)
		snprintf(why, sizeof(why), "; the driver heap refused %zu bytes (alignment %zu): raise --arena-mib",
			 failed_size, failed_align);
	else if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY)
		snprintf(why, sizeof(why), "; the device has no room for it: lower --size (faust memreport shows the plan)");
	err_fail(code, "%.*s failed: %s (%d) at %s:%d%s", name_len, call, gpu_result_name(r), (int)r, file, line,
		 why);
	return code;
}

/* >>allocation callbacks: the driver's host memory comes from our heap.
 * The spec lets a driver call these from its own threads, so they lock. */
static pthread_mutex_t heap_lock = PTHREAD_MUTEX_INITIALIZER;

static void *
heap_call(heap *h, void *orig, size_t size, size_t align, int scope)
{
	/* Mesa asks for 0 bytes when it copies an empty array (a barrier with no
	 * image barriers) and takes NULL as out of memory: give it a block. */
	if (size == 0 && !orig)
		size = 1;
	pthread_mutex_lock(&heap_lock);
	void *p = orig ? heap_realloc(h, orig, size, align, scope) : heap_alloc(h, size, align, scope);
	if (!p && size) {
		failed_size = size;
		failed_align = align;
	}
	pthread_mutex_unlock(&heap_lock);
	return p;
}

static void *VKAPI_PTR
cb_alloc(void *user, size_t size, size_t align, VkSystemAllocationScope scope)
{
	return heap_call(user, NULL, size, align, (int)scope);
}

static void *VKAPI_PTR
cb_realloc(void *user, void *orig, size_t size, size_t align, VkSystemAllocationScope scope)
{
	return heap_call(user, orig, size, align, (int)scope);
}

static void VKAPI_PTR
cb_free(void *user, void *p)
{
	pthread_mutex_lock(&heap_lock);
	heap_free(user, p);
	pthread_mutex_unlock(&heap_lock);
}

static struct gpu *notify_gpu; /* internal-allocation notifications carry no gpu */

static void
internal_note(size_t size, bool allocated)
{
	if (!notify_gpu)
		return;
	if (allocated)
		notify_gpu->driver_internal_bytes += size;
	else
		notify_gpu->driver_internal_bytes -= size;
}

static void VKAPI_PTR
cb_internal_alloc(void *user, size_t size, VkInternalAllocationType type, VkSystemAllocationScope scope)
{
	(void)user, (void)type, (void)scope;
	internal_note(size, true);
}

static void VKAPI_PTR
cb_internal_free(void *user, size_t size, VkInternalAllocationType type, VkSystemAllocationScope scope)
{
	(void)user, (void)type, (void)scope;
	internal_note(size, false);
}

/* >>validation */
static VkBool32 VKAPI_PTR
on_debug_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT types,
		 const VkDebugUtilsMessengerCallbackDataEXT *data, void *user)
{
	struct gpu *g = user;
	if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
		g->validation_errors++;
		fprintf(stderr, "faust: validation error: %s\n", data->pMessage);
	} else if ((severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) &&
		   !(types & VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT)) {
		/* performance hints (GENERAL layouts for copies) are by design */
		fprintf(stderr, "faust: validation warning: %s\n", data->pMessage);
	}
	return VK_FALSE;
}

static bool
layer_present(const char *name)
{
	uint32_t n = 0;
	VkLayerProperties props[64];
	if (vkEnumerateInstanceLayerProperties(&n, NULL) != VK_SUCCESS)
		return false;
	if (n > ARRAY_SIZE(props))
		n = ARRAY_SIZE(props);
	if (vkEnumerateInstanceLayerProperties(&n, props) < 0)
		return false;
	for (uint32_t i = 0; i < n; i++)
		if (strcmp(props[i].layerName, name) == 0)
			return true;
	return false;
}

static void
setup_callbacks(struct gpu *g, heap *h)
{
	g->heap = h;
	g->alloc = (VkAllocationCallbacks){
		.pUserData = h,
		.pfnAllocation = cb_alloc,
		.pfnReallocation = cb_realloc,
		.pfnFree = cb_free,
		.pfnInternalAllocation = cb_internal_alloc,
		.pfnInternalFree = cb_internal_free,
	};
	notify_gpu = g;
}

/* The display extensions the loader lists; the instance enables them. */
static uint32_t
display_extensions(struct gpu *g, const char **exts)
{
	static VkExtensionProperties props[256];
	uint32_t n = ARRAY_SIZE(props);
	if (vkEnumerateInstanceExtensionProperties(NULL, &n, props) < 0)
		return 0;
	bool surface = false, display = false, direct = false, acquire = false;
	for (uint32_t i = 0; i < n; i++) {
		const char *e = props[i].extensionName;
		surface |= strcmp(e, VK_KHR_SURFACE_EXTENSION_NAME) == 0;
		display |= strcmp(e, VK_KHR_DISPLAY_EXTENSION_NAME) == 0;
		direct |= strcmp(e, VK_EXT_DIRECT_MODE_DISPLAY_EXTENSION_NAME) == 0;
		acquire |= strcmp(e, VK_EXT_ACQUIRE_DRM_DISPLAY_EXTENSION_NAME) == 0;
	}
	uint32_t ne = 0;
	g->has_display = surface && display;
	g->has_acquire_drm = g->has_display && direct && acquire;
	if (g->has_display) {
		exts[ne++] = VK_KHR_SURFACE_EXTENSION_NAME;
		exts[ne++] = VK_KHR_DISPLAY_EXTENSION_NAME;
	}
	if (g->has_acquire_drm) {
		exts[ne++] = VK_EXT_DIRECT_MODE_DISPLAY_EXTENSION_NAME;
		exts[ne++] = VK_EXT_ACQUIRE_DRM_DISPLAY_EXTENSION_NAME;
	}
	return ne;
}

static int
create_instance(struct gpu *g, bool validate, bool display)
{
	VkApplicationInfo app = {VK_STRUCTURE_TYPE_APPLICATION_INFO};
	app.pApplicationName = "faust";
	app.applicationVersion = 1;
	app.pEngineName = "faust";
	/* 1.2: buffer device address and descriptor indexing are core; the
	 * validation layer Debian 12 ships knows 1.3 at most */
	app.apiVersion = VK_API_VERSION_1_2;
	const char *layers[1] = {"VK_LAYER_KHRONOS_validation"};
	const char *exts[5] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
	uint32_t ne = validate ? 1 : 0;
	VkDebugUtilsMessengerCreateInfoEXT mci = {VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
	mci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT |
			      VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT;
	mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
			  VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
			  VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
	mci.pfnUserCallback = on_debug_message;
	mci.pUserData = g;
	/* synchronization validation too: the memory plan aliases images, and
	 * a missing barrier between two owners of the same memory is a hazard
	 * only it reports */
	static const VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
	VkValidationFeaturesEXT vf = {VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT, &mci};
	vf.enabledValidationFeatureCount = ARRAY_SIZE(enables);
	vf.pEnabledValidationFeatures = enables;

	VkInstanceCreateInfo ci = {VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
	ci.pApplicationInfo = &app;
	if (validate) {
		if (!layer_present(layers[0]))
			return err_fail(FAUST_EXIT_VALIDATION,
					"--validate: VK_LAYER_KHRONOS_validation is not installed "
					"(Debian: vulkan-validationlayers)");
		ci.enabledLayerCount = 1;
		ci.ppEnabledLayerNames = layers;
		ci.pNext = &vf; /* the messenger also covers vkCreateInstance itself */
	}
	/* only when presenting could use them: a driver that opens the DRM
	 * primary node for VK_KHR_display may take DRM master from --present kms */
	if (display)
		ne += display_extensions(g, exts + ne);
	ci.enabledExtensionCount = ne;
	ci.ppEnabledExtensionNames = exts;
	VkResult r = vkCreateInstance(&ci, &g->alloc, &g->instance);
	if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
		return err_fail(FAUST_EXIT_NO_DEVICE,
				"no Vulkan driver found (vkCreateInstance: VK_ERROR_INCOMPATIBLE_DRIVER); "
				"install mesa-vulkan-drivers or set VK_DRIVER_FILES");
	if (r != VK_SUCCESS)
		return gpu_fail(r, "vkCreateInstance", __FILE__, __LINE__);
	if (validate) {
		PFN_vkCreateDebugUtilsMessengerEXT create = (PFN_vkCreateDebugUtilsMessengerEXT)
			vkGetInstanceProcAddr(g->instance, "vkCreateDebugUtilsMessengerEXT");
		if (!create)
			return err_fail(FAUST_EXIT_VULKAN, "vkCreateDebugUtilsMessengerEXT not found");
		VK_CHECK(create(g->instance, &mci, &g->alloc, &g->messenger));
	}
	g->validate = validate;
	return 0;
}

/* >>device selection */
static const char *const required_exts[] = {
	VK_KHR_ACCELERATION_STRUCTURE_EXTENSION_NAME,
	VK_KHR_RAY_TRACING_PIPELINE_EXTENSION_NAME,
	VK_KHR_DEFERRED_HOST_OPERATIONS_EXTENSION_NAME,
};

static bool
has_ext(const VkExtensionProperties *e, uint32_t n, const char *name)
{
	for (uint32_t i = 0; i < n; i++)
		if (strcmp(e[i].extensionName, name) == 0)
			return true;
	return false;
}

/* What this device can run. Both tracers need Vulkan 1.2 and a queue with
 * graphics, compute and timestamps; the pipeline tracer also the ray
 * tracing extensions and features. why: what is missing for the pipeline
 * (or, with neither, for both). */
struct device_caps {
	bool pipeline, compute;
	uint32_t family;
	bool budget, calib, dmabuf, swapchain; /* optional extensions */
};

static void
ray_tracing_caps(VkPhysicalDevice p, const VkPhysicalDeviceProperties *props, const VkExtensionProperties *exts,
		 uint32_t n, struct device_caps *c, char *why, size_t cap)
{
	for (size_t i = 0; i < ARRAY_SIZE(required_exts); i++)
		if (!has_ext(exts, n, required_exts[i])) {
			snprintf(why, cap, "no %s%s", required_exts[i],
				 props->deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU
					 ? " (lavapipe has it from Mesa 24.1)" : "");
			return;
		}
	/* the ray tracing feature structs only where the extensions exist */
	VkPhysicalDeviceRayTracingPipelineFeaturesKHR rt = {
		VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_FEATURES_KHR};
	VkPhysicalDeviceAccelerationStructureFeaturesKHR as = {
		VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_FEATURES_KHR, &rt};
	VkPhysicalDeviceVulkan12Features v12 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &as};
	VkPhysicalDeviceFeatures2 f2 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v12};
	vkGetPhysicalDeviceFeatures2(p, &f2);
	if (!rt.rayTracingPipeline || !as.accelerationStructure || !v12.bufferDeviceAddress) {
		snprintf(why, cap, "ray tracing pipeline, acceleration structure or buffer device address feature missing");
		return;
	}
	c->pipeline = true;
}

static void
device_caps(VkPhysicalDevice p, struct device_caps *c, char *why, size_t cap)
{
	memset(c, 0, sizeof(*c));
	why[0] = '\0';
	VkPhysicalDeviceProperties props;
	vkGetPhysicalDeviceProperties(p, &props);
	if (props.apiVersion < VK_API_VERSION_1_2) {
		snprintf(why, cap, "Vulkan %u.%u, faust needs 1.2", VK_API_VERSION_MAJOR(props.apiVersion),
			 VK_API_VERSION_MINOR(props.apiVersion));
		return;
	}
	static VkExtensionProperties exts[512];
	uint32_t n = ARRAY_SIZE(exts);
	VkResult r = vkEnumerateDeviceExtensionProperties(p, NULL, &n, exts);
	if (r < 0) {
		snprintf(why, cap, "cannot list its extensions (%s%s)", gpu_result_name(r),
			 r == VK_ERROR_OUT_OF_HOST_MEMORY ? ": raise --arena-mib" : "");
		return;
	}
	/* the G-buffer's rg16 snorm and r16ui storage images, and its id image
	 * declared without a format (r16ui or r32ui, one shader): both tracers */
	VkPhysicalDeviceFeatures feat;
	vkGetPhysicalDeviceFeatures(p, &feat);
	if (!feat.shaderStorageImageExtendedFormats || !feat.shaderStorageImageReadWithoutFormat ||
	    !feat.shaderStorageImageWriteWithoutFormat) {
		snprintf(why, cap, "storage image extended formats or read/write without format missing");
		return;
	}
	VkQueueFamilyProperties q[16];
	uint32_t nq = ARRAY_SIZE(q);
	vkGetPhysicalDeviceQueueFamilyProperties(p, &nq, q);
	uint32_t fam = UINT32_MAX;
	for (uint32_t i = 0; i < nq && fam == UINT32_MAX; i++) {
		VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
		if ((q[i].queueFlags & need) == need && q[i].timestampValidBits > 0)
			fam = i;
	}
	if (fam == UINT32_MAX) {
		snprintf(why, cap, "no queue family with graphics, compute and timestamps");
		return;
	}
	c->family = fam;
	c->compute = true; /* core Vulkan 1.2: compute shaders, storage buffers and images */
	ray_tracing_caps(p, &props, exts, n, c, why, cap);
	c->budget = has_ext(exts, n, VK_EXT_MEMORY_BUDGET_EXTENSION_NAME);
	c->calib = has_ext(exts, n, VK_EXT_CALIBRATED_TIMESTAMPS_EXTENSION_NAME);
	c->swapchain = has_ext(exts, n, VK_KHR_SWAPCHAIN_EXTENSION_NAME);
	c->dmabuf = has_ext(exts, n, VK_KHR_EXTERNAL_MEMORY_FD_EXTENSION_NAME) &&
		    has_ext(exts, n, VK_EXT_EXTERNAL_MEMORY_DMA_BUF_EXTENSION_NAME);
}

/* Can it run the tracer asked for? why: if not, what is missing. */
static bool
caps_allow(const struct device_caps *c, uint32_t tracer, char *why, size_t cap)
{
	if (!c->compute)
		return false; /* why says what: the version, the extensions or the queue */
	if ((tracer == GPU_TRACER_PIPELINE || tracer == GPU_TRACER_BOTH) && !c->pipeline) {
		char what[200];
		snprintf(what, sizeof(what), "%s", why);
		snprintf(why, cap, "--tracer %s needs ray tracing pipelines: %.120s",
			 tracer == GPU_TRACER_BOTH ? "both" : "pipeline", what);
		return false;
	}
	return true;
}

uint32_t
gpu_auto_tracer(VkPhysicalDeviceType type, bool has_pipeline)
{
	/* lavapipe: the compute tracer traces faster (measured: README, Performance) */
	if (!has_pipeline || type == VK_PHYSICAL_DEVICE_TYPE_CPU)
		return GPU_TRACER_COMPUTE;
	return GPU_TRACER_PIPELINE;
}

static int
type_rank(VkPhysicalDeviceType t)
{
	switch (t) {
	case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
	case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
	case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
	case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
	default: return 0;
	}
}

static const char *
type_name(VkPhysicalDeviceType t)
{
	switch (t) {
	case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
	case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
	case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
	case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
	default: return "other";
	}
}

static bool
name_matches(const char *name, const char *want)
{
	size_t n = strlen(want);
	for (const char *s = name; *s; s++) {
		size_t i = 0;
		while (i < n && s[i] && tolower((unsigned char)s[i]) == tolower((unsigned char)want[i]))
			i++;
		if (i == n)
			return true;
	}
	return false;
}

#define GPU_MAX_DEVICES 16

/* The device to use and its tracer (tracer: enum gpu_tracer asked for). */
static int
select_device(struct gpu *g, const char *want, uint32_t tracer)
{
	VkPhysicalDevice devs[GPU_MAX_DEVICES];
	uint32_t n = GPU_MAX_DEVICES;
	VkResult r = vkEnumeratePhysicalDevices(g->instance, &n, devs);
	if (r != VK_SUCCESS && r != VK_INCOMPLETE)
		return gpu_fail(r, "vkEnumeratePhysicalDevices", __FILE__, __LINE__);
	if (n == 0)
		return err_fail(FAUST_EXIT_NO_DEVICE,
				"no Vulkan device found; install mesa-vulkan-drivers (lavapipe) or a GPU driver");
	bool by_index = want && want[0] && strspn(want, "0123456789") == strlen(want);
	bool any = !want || !want[0] || strcmp(want, "auto") == 0;
	int best = -1, best_rank = -1;
	char reasons[1024] = "";
	for (uint32_t i = 0; i < n; i++) {
		VkPhysicalDeviceProperties p;
		vkGetPhysicalDeviceProperties(devs[i], &p);
		if (by_index && strtoul(want, NULL, 10) != i)
			continue;
		if (!any && !by_index && !name_matches(p.deviceName, want))
			continue;
		char why[200];
		struct device_caps c;
		device_caps(devs[i], &c, why, sizeof(why));
		if (!caps_allow(&c, tracer, why, sizeof(why))) {
			size_t len = strlen(reasons);
			snprintf(reasons + len, sizeof(reasons) - len, "%s device %u (%s): %s",
				 len ? ";" : "", i, p.deviceName, why);
			continue;
		}
		if (type_rank(p.deviceType) > best_rank) {
			best = (int)i;
			best_rank = type_rank(p.deviceType);
			g->queue_family = c.family;
			g->has_memory_budget = c.budget;
			g->has_calibrated_timestamps = c.calib;
			g->has_dmabuf_import = c.dmabuf;
			g->has_swapchain = c.swapchain && g->has_display;
			g->tracer = tracer == GPU_TRACER_PIPELINE || tracer == GPU_TRACER_COMPUTE
					    ? tracer
					    : gpu_auto_tracer(p.deviceType, c.pipeline);
			g->has_rt = tracer == GPU_TRACER_BOTH || g->tracer == GPU_TRACER_PIPELINE;
		}
	}
	if (best < 0) {
		if (!any && !reasons[0])
			return err_fail(FAUST_EXIT_NO_DEVICE, "--device %s: no such device (see faust devices)", want);
		/* the arena, not the device: the driver could not even answer */
		if (strstr(reasons, gpu_result_name(VK_ERROR_OUT_OF_HOST_MEMORY)))
			return err_fail(FAUST_EXIT_MEMORY,
					"the driver heap is too small to query the devices (it refused %zu bytes): "
					"raise --arena-mib (%s)",
					failed_size, reasons + 1);
		return err_fail(FAUST_EXIT_NO_DEVICE, "no Vulkan device can run faust:%s", reasons);
	}
	g->phys = devs[best];
	return 0;
}

int
gpu_list_devices(FILE *out, heap *driver_heap)
{
	struct gpu g;
	memset(&g, 0, sizeof(g));
	setup_callbacks(&g, driver_heap);
	TRY(create_instance(&g, false, false));
	VkPhysicalDevice devs[GPU_MAX_DEVICES];
	uint32_t n = GPU_MAX_DEVICES;
	VkResult r = vkEnumeratePhysicalDevices(g.instance, &n, devs);
	if (r != VK_SUCCESS && r != VK_INCOMPLETE)
		return gpu_fail(r, "vkEnumeratePhysicalDevices", __FILE__, __LINE__);
	fprintf(out, "%-5s %-40s %-15s %-8s %-17s %s\n", "index", "name", "type", "vulkan", "tracers", "auto");
	for (uint32_t i = 0; i < n; i++) {
		VkPhysicalDeviceProperties p;
		vkGetPhysicalDeviceProperties(devs[i], &p);
		char why[200];
		struct device_caps c;
		device_caps(devs[i], &c, why, sizeof(why));
		const char *tracers = c.pipeline ? "pipeline, compute" : c.compute ? "compute" : "none";
		fprintf(out, "%-5u %-40s %-15s %u.%u.%-4u %-17s ", i, p.deviceName, type_name(p.deviceType),
			VK_API_VERSION_MAJOR(p.apiVersion), VK_API_VERSION_MINOR(p.apiVersion),
			VK_API_VERSION_PATCH(p.apiVersion), tracers);
		if (!c.compute)
			fprintf(out, "-    cannot run faust: %s\n", why);
		else if (!c.pipeline)
			fprintf(out, "%-4s (no pipeline: %s)\n", "compute", why);
		else
			fprintf(out, "%s\n", gpu_auto_tracer(p.deviceType, true) == GPU_TRACER_PIPELINE ? "pipeline" : "compute");
		/* the compute tracer's loads (bvhaccel.h): texel buffers where the scene fits this */
		if (c.compute)
			fprintf(out, "%-5s compute tracer: texel-buffer loads up to %u texels a view, storage buffers beyond\n",
				"", p.limits.maxTexelBufferElements);
	}
	if (n == 0)
		fprintf(out, "(no Vulkan devices: install mesa-vulkan-drivers or a GPU driver)\n");
	vkDestroyInstance(g.instance, &g.alloc);
	notify_gpu = NULL;
	return 0;
}

/* >>device */
static int
instance_step(struct gpu *g, const struct gpu_options *o)
{
	return create_instance(g, o->validate, o->display);
}

static int
select_step(struct gpu *g, const struct gpu_options *o)
{
	return select_device(g, o->device, o->tracer);
}

/* The logical device, its queue and the functions the loader does not export. */
static int
device_step(struct gpu *g, const struct gpu_options *o)
{
	(void)o;
	VkPhysicalDeviceProperties2 p2 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
	if (g->has_rt) {
		g->rt_props.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_PROPERTIES_KHR;
		g->as_props.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_PROPERTIES_KHR;
		g->as_props.pNext = &g->rt_props;
		p2.pNext = &g->as_props;
	}
	vkGetPhysicalDeviceProperties2(g->phys, &p2);
	g->props = p2.properties;
	g->as_props.pNext = NULL;
	g->rt_props.pNext = NULL;
	vkGetPhysicalDeviceMemoryProperties(g->phys, &g->mem_props);
	g->trace_stages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT |
			  (g->has_rt ? VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR : 0);

	float prio = 1.0f;
	VkDeviceQueueCreateInfo qci = {VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
	qci.queueFamilyIndex = g->queue_family;
	qci.queueCount = 1;
	qci.pQueuePriorities = &prio;

	/* the compute tracer needs no feature beyond core Vulkan 1.2 */
	VkPhysicalDeviceRayTracingPipelineFeaturesKHR rt = {
		VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_FEATURES_KHR};
	rt.rayTracingPipeline = VK_TRUE;
	VkPhysicalDeviceAccelerationStructureFeaturesKHR as = {
		VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_FEATURES_KHR, &rt};
	as.accelerationStructure = VK_TRUE;
	VkPhysicalDeviceVulkan12Features v12 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &as};
	v12.bufferDeviceAddress = VK_TRUE;
	VkPhysicalDeviceFeatures2 f2 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, g->has_rt ? &v12 : NULL};
	f2.features.shaderStorageImageExtendedFormats = VK_TRUE;
	f2.features.shaderStorageImageReadWithoutFormat = VK_TRUE;
	f2.features.shaderStorageImageWriteWithoutFormat = VK_TRUE;

	const char **exts = g->enabled_exts;
	uint32_t ne = 0;
	for (size_t i = 0; g->has_rt && i < ARRAY_SIZE(required_exts); i++)
		exts[ne++] = required_exts[i];
	if (g->has_memory_budget)
		exts[ne++] = VK_EXT_MEMORY_BUDGET_EXTENSION_NAME;
	if (g->has_dmabuf_import) {
		exts[ne++] = VK_KHR_EXTERNAL_MEMORY_FD_EXTENSION_NAME;
		exts[ne++] = VK_EXT_EXTERNAL_MEMORY_DMA_BUF_EXTENSION_NAME;
	}
	if (g->has_swapchain)
		exts[ne++] = VK_KHR_SWAPCHAIN_EXTENSION_NAME;
	g->enabled_ext_count = ne;

	VkDeviceCreateInfo dci = {VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &f2};
	dci.queueCreateInfoCount = 1;
	dci.pQueueCreateInfos = &qci;
	dci.enabledExtensionCount = ne;
	dci.ppEnabledExtensionNames = exts;
	VK_CHECK(vkCreateDevice(g->phys, &dci, &g->alloc, &g->device));
	vkGetDeviceQueue(g->device, g->queue_family, 0, &g->queue);

#define X(fn)                                                                \
	g->fn = (PFN_##fn)vkGetDeviceProcAddr(g->device, #fn);               \
	if (!g->fn)                                                          \
		return err_fail(FAUST_EXIT_VULKAN, "vkGetDeviceProcAddr(%s) returned NULL", #fn);
	if (g->has_rt) {
		GPU_DEVICE_FUNCS(X)
	}
#undef X
	if (g->has_dmabuf_import)
		g->vkGetMemoryFdPropertiesKHR =
			(PFN_vkGetMemoryFdPropertiesKHR)vkGetDeviceProcAddr(g->device, "vkGetMemoryFdPropertiesKHR");
	g->has_dmabuf_import = g->vkGetMemoryFdPropertiesKHR != NULL;
	return 0;
}

/* gpu_create walks this forwards; gpu_destroy is its mirror (device, then
 * messenger and instance), and takes a partly made gpu, so the caller
 * destroys after a failure too. fail_code: for the test hook (err.h). */
static const struct gpu_step {
	const char *name;
	int (*create)(struct gpu *g, const struct gpu_options *o);
	int fail_code;
} gpu_steps[] = {
	{"instance", instance_step, FAUST_EXIT_VULKAN},
	{"device selection", select_step, FAUST_EXIT_NO_DEVICE},
	{"device", device_step, FAUST_EXIT_VULKAN},
};

int
gpu_create(struct gpu *g, heap *driver_heap, const struct gpu_options *o)
{
	memset(g, 0, sizeof(*g));
	setup_callbacks(g, driver_heap);
	for (uint32_t i = 0; i < ARRAY_SIZE(gpu_steps); i++) {
		TRY(gpu_steps[i].create(g, o));
		TRY(err_init_step(gpu_steps[i].name, gpu_steps[i].fail_code));
	}
	return 0;
}

int
gpu_destroy(struct gpu *g)
{
	if (g->device) {
		vkDeviceWaitIdle(g->device);
		vkDestroyDevice(g->device, &g->alloc);
		g->device = VK_NULL_HANDLE;
	}
	if (g->messenger) {
		PFN_vkDestroyDebugUtilsMessengerEXT destroy = (PFN_vkDestroyDebugUtilsMessengerEXT)
			vkGetInstanceProcAddr(g->instance, "vkDestroyDebugUtilsMessengerEXT");
		if (destroy)
			destroy(g->instance, g->messenger, &g->alloc);
		g->messenger = VK_NULL_HANDLE;
	}
	if (g->instance) {
		vkDestroyInstance(g->instance, &g->alloc);
		g->instance = VK_NULL_HANDLE;
	}
	notify_gpu = NULL;
	if (g->validation_errors)
		return err_fail(FAUST_EXIT_VALIDATION, "the validation layer reported %u error(s)",
				g->validation_errors);
	return 0;
}

uint32_t
gpu_memory_type(const struct gpu *g, uint32_t type_bits, VkMemoryPropertyFlags want,
		VkMemoryPropertyFlags prefer)
{
	uint32_t fallback = UINT32_MAX;
	for (uint32_t i = 0; i < g->mem_props.memoryTypeCount; i++) {
		VkMemoryPropertyFlags f = g->mem_props.memoryTypes[i].propertyFlags;
		if (!(type_bits & (1u << i)) || (f & want) != want)
			continue;
		if ((f & prefer) == prefer)
			return i;
		if (fallback == UINT32_MAX)
			fallback = i;
	}
	return fallback;
}

int
gpu_begin_once(struct gpu *g, VkCommandPool pool, VkCommandBuffer *cmd)
{
	VkCommandBufferAllocateInfo ai = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
	ai.commandPool = pool;
	ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
	ai.commandBufferCount = 1;
	VK_CHECK(vkAllocateCommandBuffers(g->device, &ai, cmd));
	VkCommandBufferBeginInfo bi = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
	bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
	VK_CHECK(vkBeginCommandBuffer(*cmd, &bi));
	return 0;
}

int
gpu_end_once(struct gpu *g, VkCommandPool pool, VkCommandBuffer cmd)
{
	VK_CHECK(vkEndCommandBuffer(cmd));
	VkSubmitInfo si = {VK_STRUCTURE_TYPE_SUBMIT_INFO};
	si.commandBufferCount = 1;
	si.pCommandBuffers = &cmd;
	VK_CHECK(vkQueueSubmit(g->queue, 1, &si, VK_NULL_HANDLE));
	VK_CHECK(vkQueueWaitIdle(g->queue));
	vkFreeCommandBuffers(g->device, pool, 1, &cmd);
	return 0;
}

void
gpu_name(struct gpu *g, VkObjectType type, uint64_t handle, const char *name)
{
	if (!g->validate)
		return;
	static PFN_vkSetDebugUtilsObjectNameEXT set;
	if (!set)
		set = (PFN_vkSetDebugUtilsObjectNameEXT)vkGetInstanceProcAddr(g->instance,
									     "vkSetDebugUtilsObjectNameEXT");
	if (!set)
		return;
	VkDebugUtilsObjectNameInfoEXT ni = {VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
	ni.objectType = type;
	ni.objectHandle = handle;
	ni.pObjectName = name;
	(void)set(g->device, &ni);
}
