/* vkd.c: VK_KHR_display presentation (see vkd.h). */
#include "vkd.h"

#include "err.h"
#include "gpumem.h"
#include "kms_select.h"
#include "vkd_select.h"
#include "vkutil.h"

#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#define VKD_MODES_MAX 64
#define VKD_PLANES_MAX 32
#define VKD_FORMATS_MAX 64
#define VKD_CARDS_MAX 16
#define VKD_ACQUIRE_TIMEOUT_NS 1000000000ull /* a 1 Hz display still gives an image in time */
/* a display call said the display is not ours to drive: acquire it */
#define VKD_NEEDS_ACQUIRE 66

struct vkd {
	struct gpu *g;
	arena *a;
	struct vkd_options o;
	/* the choice */
	VkDisplayKHR display;
	VkDisplayModeKHR mode;
	char name[64];
	uint32_t mode_w, mode_h, refresh_mhz;
	uint32_t plane, stack_index;
	VkDisplayPlaneAlphaFlagBitsKHR alpha;
	/* VK_EXT_acquire_drm_display */
	PFN_vkGetDrmDisplayEXT get_drm_display;
	PFN_vkAcquireDrmDisplayEXT acquire_drm_display;
	PFN_vkReleaseDisplayEXT release_display;
	int drm_fd;
	char card[64];
	bool acquired;
	/* surface and swapchain */
	VkSurfaceKHR surface;
	VkSwapchainKHR swapchain;
	VkSurfaceFormatKHR format;
	bool swap_rb;
	uint32_t width, height; /* swapchain extent = the planned buffer's size */
	uint32_t image_count;
	VkImage images[VKD_IMAGES_MAX];
	VkSemaphore presentable[VKD_IMAGES_MAX]; /* per image: its copy is done */
	VkSemaphore acquired_sem;                /* one frame in flight: one is enough */
	bool suboptimal;
	VkBuffer words; /* the renderer's planned display-sized buffer present.comp writes */
	/* state */
	bool lost; /* VKD_DISPLAY_LOST reported; logged once */
	bool surface_lost;
	uint64_t recreations;
};

/* results that mean the display is not ours (yet), not a bug */
static bool
display_held(VkResult r)
{
	return r == VK_ERROR_INITIALIZATION_FAILED || r == VK_ERROR_NATIVE_WINDOW_IN_USE_KHR;
}

static int
display_lost(struct vkd *v, const char *call, VkResult r)
{
	if (!v->lost)
		err_fail(0, "display %s lost: %s returned %s; retrying", v->name, call, gpu_result_name(r));
	v->lost = true;
	v->surface_lost |= r == VK_ERROR_SURFACE_LOST_KHR;
	return VKD_DISPLAY_LOST;
}

/* >>probe: the driver's displays and modes into vkd_select's tables */

struct probe {
	VkDisplayKHR handles[VKD_DISPLAYS_MAX];
	VkSurfaceTransformFlagsKHR transforms[VKD_DISPLAYS_MAX];
	VkDisplayModePropertiesKHR *modes[VKD_DISPLAYS_MAX];
	struct vkd_display_info info[VKD_DISPLAYS_MAX];
	struct vkd_mode_info *mode_info[VKD_DISPLAYS_MAX];
	char names[VKD_DISPLAYS_MAX][64];
	struct vkd_tables t;
};

static uint32_t
probe_index(const struct probe *p, VkDisplayKHR d)
{
	for (uint32_t i = 0; d != VK_NULL_HANDLE && i < p->t.display_count; i++)
		if (p->handles[i] == d)
			return i;
	return VKD_NONE;
}

static int
probe_modes(struct vkd *v, struct probe *p, uint32_t i)
{
	uint32_t n = VKD_MODES_MAX;
	p->modes[i] = arena_push(v->a, VkDisplayModePropertiesKHR, VKD_MODES_MAX);
	p->mode_info[i] = arena_push(v->a, struct vkd_mode_info, VKD_MODES_MAX);
	VkResult r = vkGetDisplayModePropertiesKHR(v->g->phys, p->handles[i], &n, p->modes[i]);
	if (display_held(r))
		return VKD_NEEDS_ACQUIRE;
	if (r != VK_SUCCESS && r != VK_INCOMPLETE)
		return gpu_fail(r, "vkGetDisplayModePropertiesKHR", __FILE__, __LINE__);
	for (uint32_t j = 0; j < n; j++) {
		const VkDisplayModeParametersKHR *m = &p->modes[i][j].parameters;
		p->mode_info[i][j] = (struct vkd_mode_info){m->visibleRegion.width, m->visibleRegion.height,
							    m->refreshRate};
	}
	p->info[i].modes = p->mode_info[i];
	p->info[i].mode_count = n;
	return 0;
}

/* Every display the driver lists (only: just that one, acquired, listed or
 * not). Tables in the arena: the caller's temp scope. */
static int
probe(struct vkd *v, VkDisplayKHR only, struct probe *p)
{
	memset(p, 0, sizeof(*p));
	p->t.displays = p->info;
	VkDisplayPropertiesKHR *props = arena_push(v->a, VkDisplayPropertiesKHR, VKD_DISPLAYS_MAX);
	uint32_t n = VKD_DISPLAYS_MAX;
	VkResult r = vkGetPhysicalDeviceDisplayPropertiesKHR(v->g->phys, &n, props);
	if (display_held(r) && only == VK_NULL_HANDLE)
		return VKD_NEEDS_ACQUIRE;
	if (r != VK_SUCCESS && r != VK_INCOMPLETE) {
		/* NVIDIA's driver on a headless server answers VK_ERROR_UNKNOWN:
		 * no display to drive, not a failure of faust's */
		if (v->o.probe)
			return VKD_UNAVAILABLE;
		return err_fail(FAUST_EXIT_DISPLAY,
				"no display on %s: the driver cannot list displays "
				"(vkGetPhysicalDeviceDisplayPropertiesKHR: %s): use --present kms or headless",
				v->g->props.deviceName, gpu_result_name(r));
	}
	for (uint32_t i = 0; i < n; i++) {
		if (only != VK_NULL_HANDLE && props[i].display != only)
			continue;
		uint32_t k = p->t.display_count++;
		p->handles[k] = props[i].display;
		p->transforms[k] = props[i].supportedTransforms;
		snprintf(p->names[k], sizeof(p->names[k]), "%s",
			 props[i].displayName ? props[i].displayName : "(unnamed)");
		p->info[k] = (struct vkd_display_info){p->names[k], props[i].physicalResolution.width,
						       props[i].physicalResolution.height, NULL, 0};
	}
	if (only != VK_NULL_HANDLE && p->t.display_count == 0) {
		/* acquired but not listed: its DRM connector name will do */
		p->handles[0] = only;
		p->transforms[0] = VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR;
		snprintf(p->names[0], sizeof(p->names[0]), "%s", v->name);
		p->info[0] = (struct vkd_display_info){p->names[0], 0, 0, NULL, 0};
		p->t.display_count = 1;
	}
	for (uint32_t i = 0; i < p->t.display_count; i++)
		TRY(probe_modes(v, p, i));
	return 0;
}

/* >>planes */

static int
plane_info(struct vkd *v, const struct probe *p, uint32_t di, uint32_t i, const VkDisplayPlanePropertiesKHR *pp,
	   struct vkd_plane_info *out)
{
	memset(out, 0, sizeof(*out));
	out->current_display = probe_index(p, pp->currentDisplay);
	out->stack_index = pp->currentStackIndex;
	VkDisplayKHR sup[VKD_DISPLAYS_MAX];
	uint32_t ns = VKD_DISPLAYS_MAX;
	VkResult r = vkGetDisplayPlaneSupportedDisplaysKHR(v->g->phys, i, &ns, sup);
	if (r != VK_SUCCESS && r != VK_INCOMPLETE)
		return gpu_fail(r, "vkGetDisplayPlaneSupportedDisplaysKHR", __FILE__, __LINE__);
	for (uint32_t j = 0; j < ns; j++) {
		uint32_t k = probe_index(p, sup[j]);
		if (k != VKD_NONE)
			out->displays |= 1u << k;
	}
	if (!(out->displays & (1u << di)))
		return 0;
	VkDisplayPlaneCapabilitiesKHR c;
	VK_CHECK(vkGetDisplayPlaneCapabilitiesKHR(v->g->phys, v->mode, i, &c));
	out->alpha = c.supportedAlpha;
	out->min_src = c.minSrcExtent;
	out->max_src = c.maxSrcExtent;
	out->min_dst = c.minDstExtent;
	out->max_dst = c.maxDstExtent;
	return 0;
}

static int
pick_plane(struct vkd *v, const struct probe *p, uint32_t di)
{
	VkDisplayPlanePropertiesKHR pp[VKD_PLANES_MAX];
	uint32_t n = VKD_PLANES_MAX;
	VkResult r = vkGetPhysicalDeviceDisplayPlanePropertiesKHR(v->g->phys, &n, pp);
	if (r != VK_SUCCESS && r != VK_INCOMPLETE)
		return gpu_fail(r, "vkGetPhysicalDeviceDisplayPlanePropertiesKHR", __FILE__, __LINE__);
	struct vkd_plane_info info[VKD_PLANES_MAX];
	for (uint32_t i = 0; i < n; i++)
		TRY(plane_info(v, p, di, i, &pp[i], &info[i]));
	uint32_t k = vkd_pick_plane(info, n, di, v->mode_w, v->mode_h);
	if (k == VKD_NONE)
		return err_fail(FAUST_EXIT_DISPLAY, "no plane of %s can show display %s at %ux%u (%u planes)",
				v->g->props.deviceName, v->name, v->mode_w, v->mode_h, n);
	v->plane = k;
	v->stack_index = info[k].stack_index;
	v->alpha = vkd_pick_alpha(info[k].alpha);
	return 0;
}

/* >>choice: display, mode and plane */

static int
take_choice(struct vkd *v, const struct probe *p, const struct vkd_choice *c)
{
	const VkDisplayModePropertiesKHR *m = &p->modes[c->display][c->mode];
	v->display = p->handles[c->display];
	v->mode = m->displayMode;
	snprintf(v->name, sizeof(v->name), "%s", p->names[c->display]);
	v->mode_w = m->parameters.visibleRegion.width;
	v->mode_h = m->parameters.visibleRegion.height;
	v->refresh_mhz = m->parameters.refreshRate;
	if (!(p->transforms[c->display] & VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR))
		return err_fail(FAUST_EXIT_DISPLAY, "display %s cannot be shown untransformed (transforms 0x%x)",
				v->name, p->transforms[c->display]);
	return pick_plane(v, p, c->display);
}

/* only: the acquired display, else VK_NULL_HANDLE for all the driver lists */
static int
choose(struct vkd *v, VkDisplayKHR only)
{
	arena_temp t = arena_temp_begin(v->a);
	struct probe *p = arena_push(v->a, struct probe, 1);
	const char *connector = only ? NULL : v->o.connector;
	int st = probe(v, only, p);
	if (st == 0 && vkd_find_display(&p->t, connector) == VKD_NONE) {
		/* Mesa lists only the displays it can drive itself */
		if (only == VK_NULL_HANDLE && v->g->has_acquire_drm && !v->o.probe)
			st = VKD_NEEDS_ACQUIRE;
		else if (v->o.probe)
			st = VKD_UNAVAILABLE;
	}
	struct vkd_choice c;
	if (st == 0)
		st = vkd_select(&p->t, v->g->props.deviceName, connector, v->o.mode, &c);
	if (st == 0)
		st = take_choice(v, p, &c);
	arena_temp_end(t);
	return st;
}

/* >>acquire: VK_EXT_acquire_drm_display */

/* The display behind the wanted connected connector on fd; VK_NULL_HANDLE
 * if none (or fd is another device's card). */
static VkDisplayKHR
drm_display(struct vkd *v, int fd)
{
	VkDisplayKHR d = VK_NULL_HANDLE;
	drmModeResPtr res = drmModeGetResources(fd);
	for (int i = 0; res && i < res->count_connectors && d == VK_NULL_HANDLE; i++) {
		drmModeConnectorPtr c = drmModeGetConnector(fd, res->connectors[i]);
		if (c == NULL)
			continue;
		char name[48];
		kms_connector_name(c->connector_type, c->connector_type_id, name, sizeof(name));
		bool want = c->connection == DRM_MODE_CONNECTED &&
			    (v->o.connector == NULL || v->o.connector[0] == '\0' || strcmp(v->o.connector, "auto") == 0 ||
			     strcmp(v->o.connector, name) == 0);
		uint32_t id = c->connector_id;
		drmModeFreeConnector(c);
		if (!want)
			continue;
		VkResult r = v->get_drm_display(v->g->phys, fd, id, &d);
		if (r != VK_SUCCESS)
			d = VK_NULL_HANDLE;
		if (r == VK_ERROR_UNKNOWN)
			break; /* not this device's card */
		if (d != VK_NULL_HANDLE)
			snprintf(v->name, sizeof(v->name), "%s", name);
	}
	if (res)
		drmModeFreeResources(res);
	return d;
}

static void
card_path(const char *card, char *buf, size_t cap)
{
	snprintf(buf, cap, strchr(card, '/') ? "%s" : "/dev/dri/%s", card);
}

static int
acquire_on(struct vkd *v, const char *path, VkDisplayKHR d, int fd)
{
	/* the first opener is master already; SetMaster covers a dropped one */
	if (drmSetMaster(fd) != 0 && !drmIsMaster(fd))
		return err_fail(FAUST_EXIT_DISPLAY,
				"cannot become DRM master on %s to acquire display %s (a display server runs?): "
				"use --present headless",
				path, v->name);
	VkResult r = v->acquire_drm_display(v->g->phys, fd, d);
	if (r != VK_SUCCESS)
		return err_fail(FAUST_EXIT_DISPLAY, "vkAcquireDrmDisplayEXT(%s, %s) failed: %s; use --present kms",
				path, v->name, gpu_result_name(r));
	v->drm_fd = fd;
	v->display = d;
	v->acquired = true;
	const char *slash = strrchr(path, '/');
	snprintf(v->card, sizeof(v->card), "%s", slash ? slash + 1 : path);
	return 0;
}

static int
acquire_drm(struct vkd *v)
{
	struct gpu *g = v->g;
	if (!g->has_acquire_drm)
		return err_fail(FAUST_EXIT_DISPLAY,
				"%s lists no usable display and has no VK_EXT_acquire_drm_display to take one: "
				"use --present kms or headless",
				g->props.deviceName);
	v->get_drm_display = (PFN_vkGetDrmDisplayEXT)vkGetInstanceProcAddr(g->instance, "vkGetDrmDisplayEXT");
	v->acquire_drm_display =
		(PFN_vkAcquireDrmDisplayEXT)vkGetInstanceProcAddr(g->instance, "vkAcquireDrmDisplayEXT");
	v->release_display = (PFN_vkReleaseDisplayEXT)vkGetInstanceProcAddr(g->instance, "vkReleaseDisplayEXT");
	if (!v->get_drm_display || !v->acquire_drm_display || !v->release_display)
		return err_fail(FAUST_EXIT_VULKAN, "vkGetInstanceProcAddr: VK_EXT_acquire_drm_display entry points missing");
	uint32_t opened = 0;
	for (int i = 0; i < (v->o.card ? 1 : VKD_CARDS_MAX); i++) {
		char path[64];
		if (v->o.card)
			card_path(v->o.card, path, sizeof(path));
		else
			snprintf(path, sizeof(path), "/dev/dri/card%d", i);
		int fd = open(path, O_RDWR | O_CLOEXEC);
		if (fd < 0)
			continue;
		opened++;
		VkDisplayKHR d = drm_display(v, fd);
		if (d != VK_NULL_HANDLE) {
			int st = acquire_on(v, path, d, fd);
			if (st != 0)
				close(fd);
			return st;
		}
		close(fd);
	}
	if (opened == 0) /* no DRM device to acquire from either */
		return err_fail(FAUST_EXIT_DISPLAY, "no display on %s: use --present kms or headless",
				g->props.deviceName);
	return err_fail(FAUST_EXIT_DISPLAY,
			"no display on %s (none listed; no connected connector%s%s of it to acquire on %s): "
			"use --present kms or headless",
			g->props.deviceName, v->o.connector ? " " : "", v->o.connector ? v->o.connector : "",
			v->o.card ? v->o.card : "/dev/dri/card*");
}

/* >>swapchain */

static VkCompositeAlphaFlagBitsKHR
composite_alpha(VkCompositeAlphaFlagsKHR supported)
{
	if (supported & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
		return VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
	for (uint32_t b = 1; b != 0; b <<= 1)
		if (supported & b)
			return (VkCompositeAlphaFlagBitsKHR)b;
	return VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
}

static void
semaphores_destroy(struct vkd *v)
{
	for (uint32_t i = VKD_IMAGES_MAX; i-- > 0;)
		if (v->presentable[i]) {
			vkDestroySemaphore(v->g->device, v->presentable[i], &v->g->alloc);
			v->presentable[i] = VK_NULL_HANDLE;
		}
}

/* A new swapchain on v->surface (retiring the old one) at v->width x
 * v->height, its images and their semaphores. Returns the failing call's
 * result; *call names it. */
static VkResult
swapchain_create(struct vkd *v, const VkSurfaceCapabilitiesKHR *caps, const char **call)
{
	struct gpu *g = v->g;
	VkSwapchainCreateInfoKHR sci = {VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
	sci.surface = v->surface;
	sci.minImageCount = vkd_image_count(caps->minImageCount, caps->maxImageCount, VKD_IMAGES_MAX);
	sci.imageFormat = v->format.format;
	sci.imageColorSpace = v->format.colorSpace;
	sci.imageExtent = (VkExtent2D){v->width, v->height};
	sci.imageArrayLayers = 1;
	sci.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
	sci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
	sci.preTransform = (caps->supportedTransforms & VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR)
				   ? VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR
				   : caps->currentTransform;
	sci.compositeAlpha = composite_alpha(caps->supportedCompositeAlpha);
	sci.presentMode = VK_PRESENT_MODE_FIFO_KHR; /* the one mode every driver has */
	sci.clipped = VK_TRUE;
	sci.oldSwapchain = v->swapchain;
	*call = "vkCreateSwapchainKHR";
	if (sci.minImageCount == 0)
		return VK_ERROR_INITIALIZATION_FAILED;
	VkSwapchainKHR sc = VK_NULL_HANDLE;
	VkResult r = vkCreateSwapchainKHR(g->device, &sci, &g->alloc, &sc);
	/* the old one is retired whether or not the new one came */
	if (v->swapchain)
		vkDestroySwapchainKHR(g->device, v->swapchain, &g->alloc);
	v->swapchain = sc;
	semaphores_destroy(v);
	if (r != VK_SUCCESS)
		return r;
	uint32_t n = VKD_IMAGES_MAX;
	*call = "vkGetSwapchainImagesKHR";
	r = vkGetSwapchainImagesKHR(g->device, sc, &n, v->images);
	if (r != VK_SUCCESS)
		return r; /* VK_INCOMPLETE: more images than VKD_IMAGES_MAX */
	v->image_count = n;
	*call = "vkCreateSemaphore";
	VkSemaphoreCreateInfo si = {VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
	for (uint32_t i = 0; i < n && r == VK_SUCCESS; i++)
		r = vkCreateSemaphore(g->device, &si, &g->alloc, &v->presentable[i]);
	return r;
}

static int
pick_format(struct vkd *v)
{
	VkSurfaceFormatKHR f[VKD_FORMATS_MAX];
	uint32_t n = VKD_FORMATS_MAX;
	VkResult r = vkGetPhysicalDeviceSurfaceFormatsKHR(v->g->phys, v->surface, &n, f);
	if (r != VK_SUCCESS && r != VK_INCOMPLETE)
		return gpu_fail(r, "vkGetPhysicalDeviceSurfaceFormatsKHR", __FILE__, __LINE__);
	uint32_t k = vkd_pick_format(f, n, &v->swap_rb);
	if (k == VKD_NONE)
		return err_fail(FAUST_EXIT_DISPLAY,
				"display %s offers no 8-bit RGBA/BGRA sRGB format (%u formats): use --present kms",
				v->name, n);
	v->format = f[k];
	return 0;
}

static VkResult
surface_create(struct vkd *v)
{
	VkDisplaySurfaceCreateInfoKHR ci = {VK_STRUCTURE_TYPE_DISPLAY_SURFACE_CREATE_INFO_KHR};
	ci.displayMode = v->mode;
	ci.planeIndex = v->plane;
	ci.planeStackIndex = v->stack_index;
	ci.transform = VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR;
	ci.globalAlpha = 1.0f;
	ci.alphaMode = v->alpha;
	ci.imageExtent = (VkExtent2D){v->mode_w, v->mode_h};
	return vkCreateDisplayPlaneSurfaceKHR(v->g->instance, &ci, &v->g->alloc, &v->surface);
}

static void
surface_destroy(struct vkd *v)
{
	struct gpu *g = v->g;
	semaphores_destroy(v);
	if (v->swapchain)
		vkDestroySwapchainKHR(g->device, v->swapchain, &g->alloc);
	v->swapchain = VK_NULL_HANDLE;
	if (v->surface)
		vkDestroySurfaceKHR(g->instance, v->surface, &g->alloc);
	v->surface = VK_NULL_HANDLE;
}

/* First surface and swapchain: sets the format and the size the plan takes. */
static int
output_create(struct vkd *v)
{
	struct gpu *g = v->g;
	VkResult r = surface_create(v);
	if (display_held(r))
		return VKD_NEEDS_ACQUIRE;
	if (r != VK_SUCCESS)
		return gpu_fail(r, "vkCreateDisplayPlaneSurfaceKHR", __FILE__, __LINE__);
	VkBool32 ok = VK_FALSE;
	VK_CHECK(vkGetPhysicalDeviceSurfaceSupportKHR(g->phys, g->queue_family, v->surface, &ok));
	if (!ok)
		return err_fail(FAUST_EXIT_DISPLAY, "queue family %u of %s cannot present to display %s: use --present kms",
				g->queue_family, g->props.deviceName, v->name);
	TRY(pick_format(v));
	VkSurfaceCapabilitiesKHR caps;
	VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(g->phys, v->surface, &caps));
	if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT))
		return err_fail(FAUST_EXIT_DISPLAY,
				"display %s: swapchain images cannot be copied to (no TRANSFER_DST usage): use --present kms",
				v->name);
	if (vkd_image_count(caps.minImageCount, caps.maxImageCount, VKD_IMAGES_MAX) == 0)
		return err_fail(FAUST_EXIT_DISPLAY, "display %s wants at least %u swapchain images, faust takes %u",
				v->name, caps.minImageCount, VKD_IMAGES_MAX);
	VkExtent2D e = vkd_extent(&caps, v->mode_w, v->mode_h);
	v->width = e.width;
	v->height = e.height;
	const char *call;
	r = swapchain_create(v, &caps, &call);
	if (display_held(r))
		return VKD_NEEDS_ACQUIRE;
	if (r != VK_SUCCESS)
		return gpu_fail(r, call, __FILE__, __LINE__);
	return 0;
}

/* Out of date, suboptimal, or back from a loss: a swapchain of the planned
 * size again. 0, VKD_DISPLAY_LOST or a failure. */
static int
recreate(struct vkd *v)
{
	struct gpu *g = v->g;
	VK_CHECK(vkDeviceWaitIdle(g->device));
	VkSurfaceCapabilitiesKHR caps;
	VkResult r = vkGetPhysicalDeviceSurfaceCapabilitiesKHR(g->phys, v->surface, &caps);
	if (r == VK_ERROR_SURFACE_LOST_KHR)
		return display_lost(v, "vkGetPhysicalDeviceSurfaceCapabilitiesKHR", r);
	if (r != VK_SUCCESS)
		return gpu_fail(r, "vkGetPhysicalDeviceSurfaceCapabilitiesKHR", __FILE__, __LINE__);
	VkExtent2D e = vkd_extent(&caps, v->mode_w, v->mode_h);
	if (e.width != v->width || e.height != v->height) {
		/* the plan holds a buffer of the first size; allocating another is not allowed */
		if (!v->lost)
			err_fail(0, "display %s is now %ux%u, faust planned %ux%u; waiting for it to come back",
				 v->name, e.width, e.height, v->width, v->height);
		v->lost = true;
		return VKD_DISPLAY_LOST;
	}
	const char *call;
	r = swapchain_create(v, &caps, &call);
	if (r == VK_SUCCESS) {
		v->recreations++;
		v->suboptimal = false;
		return 0;
	}
	if (display_held(r) || r == VK_ERROR_SURFACE_LOST_KHR || r == VK_ERROR_OUT_OF_DATE_KHR)
		return display_lost(v, call, r);
	return gpu_fail(r, call, __FILE__, __LINE__);
}

/* >>open */

int
vkd_open(arena *a, struct gpu *g, const struct vkd_options *o, struct vkd **out)
{
	*out = NULL;
	uint32_t w, h, hz;
	TRY(vkd_parse_mode(o->mode, &w, &h, &hz)); /* bad text is a usage error, display or not */
	if (!g->has_display)
		return o->probe ? VKD_UNAVAILABLE
				: err_fail(FAUST_EXIT_DISPLAY,
					   "--present vk-display: no Vulkan driver here offers VK_KHR_display "
					   "(%s has none; lavapipe never does): use --present kms",
					   g->props.deviceName);
	if (!g->has_swapchain)
		return o->probe ? VKD_UNAVAILABLE
				: err_fail(FAUST_EXIT_DISPLAY, "--present vk-display: %s has no VK_KHR_swapchain: use --present kms",
					   g->props.deviceName);
	struct vkd *v = arena_push(a, struct vkd, 1);
	memset(v, 0, sizeof(*v));
	v->g = g;
	v->a = a;
	v->o = *o;
	v->drm_fd = -1;
	*out = v;
	int st = choose(v, VK_NULL_HANDLE);
	if (st == 0)
		st = output_create(v);
	if (st == VKD_NEEDS_ACQUIRE && !o->probe && !v->acquired) {
		surface_destroy(v);
		st = acquire_drm(v);
		if (st == 0)
			st = choose(v, v->display);
		if (st == 0)
			st = output_create(v);
	}
	if (st == VKD_NEEDS_ACQUIRE && !o->probe)
		st = err_fail(FAUST_EXIT_DISPLAY, "display %s is held by another client: use --present kms or headless",
			      v->name);
	if (st == VKD_NEEDS_ACQUIRE)
		st = VKD_UNAVAILABLE;
	if (st != 0) {
		/* nothing of it outlives a failed open (the caller closes only what opened) */
		vkd_close(v);
		*out = NULL;
	}
	return st;
}

void
vkd_size(const struct vkd *v, uint32_t *width, uint32_t *height)
{
	*width = v->width;
	*height = v->height;
}

void
vkd_word_format(const struct vkd *v, uint32_t *swap_rb, uint32_t *or_mask)
{
	*swap_rb = v->swap_rb ? 1u : 0u;
	*or_mask = 0xff000000u; /* opaque, whatever alpha mode the plane uses */
}

int
vkd_create(struct vkd *v, VkBuffer words)
{
	struct gpu *g = v->g;
	v->words = words;
	VkSemaphoreCreateInfo si = {VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
	VK_CHECK(vkCreateSemaphore(g->device, &si, &g->alloc, &v->acquired_sem));
	return 0;
}

/* >>frame */

int
vkd_acquire(struct vkd *v, uint32_t *image)
{
	for (int attempt = 0; attempt < 2; attempt++) {
		if (v->swapchain == VK_NULL_HANDLE)
			return display_lost(v, "vkCreateSwapchainKHR", VK_ERROR_OUT_OF_DATE_KHR);
		VkResult r = vkAcquireNextImageKHR(v->g->device, v->swapchain, VKD_ACQUIRE_TIMEOUT_NS, v->acquired_sem,
						   VK_NULL_HANDLE, image);
		if (r == VK_SUCCESS || r == VK_SUBOPTIMAL_KHR) {
			/* suboptimal still signals the semaphore: show it, then recreate */
			v->suboptimal = r == VK_SUBOPTIMAL_KHR;
			return 0;
		}
		if (r == VK_ERROR_OUT_OF_DATE_KHR && attempt == 0) {
			TRY(recreate(v));
			continue;
		}
		if (r == VK_TIMEOUT || r == VK_NOT_READY || r == VK_ERROR_SURFACE_LOST_KHR ||
		    r == VK_ERROR_OUT_OF_DATE_KHR)
			return display_lost(v, "vkAcquireNextImageKHR", r);
		return gpu_fail(r, "vkAcquireNextImageKHR", __FILE__, __LINE__);
	}
	return VKD_DISPLAY_LOST;
}

void
vkd_record_copy(struct vkd *v, VkCommandBuffer cmd, uint32_t image)
{
	/* the scale shader's words, and the acquired image out of whatever
	 * layout presentation left it in (its contents are all overwritten) */
	/* TRANSFER in the source stages: chains with the acquire semaphore's wait */
	const VkPipelineStageFlags src = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
	vkutil_barrier(cmd, src, VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
	vkutil_image_barrier(cmd, v->images[image], VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, src, 0,
			     VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
	vkutil_copy_buffer_to_image(cmd, v->words, v->images[image], VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, v->width,
				    v->height);
	/* dst access 0: the present's semaphore makes it visible */
	vkutil_image_barrier(cmd, v->images[image], VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
			     VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
			     VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0);
}

int
vkd_submit_present(struct vkd *v, VkCommandBuffer cmd, VkFence fence, uint32_t image)
{
	struct gpu *g = v->g;
	VkPipelineStageFlags wait = VK_PIPELINE_STAGE_TRANSFER_BIT;
	VkSubmitInfo si = {VK_STRUCTURE_TYPE_SUBMIT_INFO};
	si.waitSemaphoreCount = 1;
	si.pWaitSemaphores = &v->acquired_sem;
	si.pWaitDstStageMask = &wait;
	si.commandBufferCount = 1;
	si.pCommandBuffers = &cmd;
	si.signalSemaphoreCount = 1;
	si.pSignalSemaphores = &v->presentable[image];
	VK_CHECK(vkQueueSubmit(g->queue, 1, &si, fence));
	VK_CHECK(vkWaitForFences(g->device, 1, &fence, VK_TRUE, UINT64_MAX));
	VK_CHECK(vkResetFences(g->device, 1, &fence));
	VkPresentInfoKHR pi = {VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
	pi.waitSemaphoreCount = 1;
	pi.pWaitSemaphores = &v->presentable[image];
	pi.swapchainCount = 1;
	pi.pSwapchains = &v->swapchain;
	pi.pImageIndices = &image;
	VkResult r = vkQueuePresentKHR(g->queue, &pi);
	if (r == VK_SUCCESS && !v->suboptimal)
		return 0;
	if (r == VK_SUCCESS || r == VK_SUBOPTIMAL_KHR || r == VK_ERROR_OUT_OF_DATE_KHR)
		return recreate(v);
	if (r == VK_ERROR_SURFACE_LOST_KHR || display_held(r))
		return display_lost(v, "vkQueuePresentKHR", r);
	return gpu_fail(r, "vkQueuePresentKHR", __FILE__, __LINE__);
}

int
vkd_check_display(struct vkd *v)
{
	struct gpu *g = v->g;
	VK_CHECK(vkDeviceWaitIdle(g->device));
	if (v->surface_lost)
		surface_destroy(v);
	if (v->surface == VK_NULL_HANDLE) {
		/* an unplug releases an acquired display: take it again. A
		 * failure means it is still ours or still gone: the surface
		 * below tells which, so the result is not an error here. */
		VkResult again = v->acquired ? v->acquire_drm_display(g->phys, v->drm_fd, v->display) : VK_SUCCESS;
		(void)again;
		VkBool32 ok = VK_FALSE;
		if (surface_create(v) != VK_SUCCESS ||
		    vkGetPhysicalDeviceSurfaceSupportKHR(g->phys, g->queue_family, v->surface, &ok) != VK_SUCCESS ||
		    !ok) {
			surface_destroy(v);
			return VKD_DISPLAY_LOST;
		}
		v->surface_lost = false;
	}
	TRY(recreate(v));
	v->lost = false;
	return 0;
}

static const char *
format_name(VkFormat f)
{
	switch (f) {
	case VK_FORMAT_B8G8R8A8_UNORM: return "B8G8R8A8_UNORM";
	case VK_FORMAT_B8G8R8A8_SRGB: return "B8G8R8A8_SRGB";
	case VK_FORMAT_R8G8B8A8_UNORM: return "R8G8B8A8_UNORM";
	case VK_FORMAT_R8G8B8A8_SRGB: return "R8G8B8A8_SRGB";
	case VK_FORMAT_A8B8G8R8_UNORM_PACK32: return "A8B8G8R8_UNORM";
	case VK_FORMAT_A8B8G8R8_SRGB_PACK32: return "A8B8G8R8_SRGB";
	default: return "?";
	}
}

void
vkd_describe(const struct vkd *v, char *buf, size_t cap)
{
	char acq[96] = "";
	if (v->acquired)
		snprintf(acq, sizeof(acq), ", acquired on %s", v->card);
	snprintf(buf, cap, "%s %ux%u@%u.%03u, plane %u stack %u, %u images %s FIFO%s", v->name, v->mode_w, v->mode_h,
		 v->refresh_mhz / 1000u, v->refresh_mhz % 1000u, v->plane, v->stack_index, v->image_count,
		 format_name(v->format.format), acq);
}

void
vkd_destroy(struct vkd *v)
{
	if (v == NULL)
		return;
	struct gpu *g = v->g;
	if (g->device)
		vkDeviceWaitIdle(g->device);
	if (v->acquired_sem)
		vkDestroySemaphore(g->device, v->acquired_sem, &g->alloc);
	v->acquired_sem = VK_NULL_HANDLE;
	v->words = VK_NULL_HANDLE; /* the renderer's, and it goes next */
}

void
vkd_close(struct vkd *v)
{
	if (v == NULL)
		return;
	vkd_destroy(v); /* a close without a destroy (a failed open or create) */
	surface_destroy(v);
	if (v->acquired && v->release_display) {
		VkResult r = v->release_display(v->g->phys, v->display);
		if (r != VK_SUCCESS)
			gpu_fail(r, "vkReleaseDisplayEXT", __FILE__, __LINE__);
	}
	v->acquired = false;
	if (v->drm_fd >= 0)
		close(v->drm_fd);
	v->drm_fd = -1;
}
