/* kms.c: libdrm page-flip presentation (see kms.h). */
#include "kms.h"

#include "err.h"
#include "kms_select.h"

#include <errno.h>
#include <fcntl.h>
#include <gbm.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>
#include <xf86drm.h>
#include <xf86drmMode.h>
#include <drm_fourcc.h>

#define KMS_CARDS_MAX 16
#define KMS_FLIP_TIMEOUT_MS 1000 /* a 1 Hz display still flips in time */

enum kms_alloc { KMS_ALLOC_DUMB, KMS_ALLOC_GBM };

struct kms_props {
	uint32_t conn_crtc_id;
	uint32_t crtc_mode_id, crtc_active;
	uint32_t plane_fb_id, plane_crtc_id, plane_src_x, plane_src_y, plane_src_w, plane_src_h;
	uint32_t plane_crtc_x, plane_crtc_y, plane_crtc_w, plane_crtc_h;
};

struct kms {
	int fd;
	char card[48];      /* "card0" */
	char path[48];      /* "/dev/dri/card0" */
	char conn_name[48];
	uint32_t conn_id, crtc_id, plane_id; /* plane_id 0: none (legacy) */
	drmModeModeInfo mode;
	uint32_t alloc;     /* enum kms_alloc */
	int atomic;
	int prime;          /* every buffer exported */
	uint32_t count;
	struct kms_buffer buf[KMS_BUFFERS_MAX];
	uint32_t fb_id[KMS_BUFFERS_MAX];
	uint32_t handle[KMS_BUFFERS_MAX];
	uint64_t map_size[KMS_BUFFERS_MAX];
	struct gbm_device *gbm;
	struct gbm_bo *bo[KMS_BUFFERS_MAX];
	void *bo_map_data[KMS_BUFFERS_MAX];
	struct kms_props props;
	uint32_t mode_blob;
	/* what the CRTC showed at open, put back by kms_close */
	int saved_valid;
	drmModeModeInfo saved_mode;
	uint32_t saved_fb, saved_x, saved_y, saved_mode_valid;
	/* state */
	int modeset_done;
	int flip_pending;
	int lost;           /* KMS_DISPLAY_LOST reported; logged once */
	uint32_t front;     /* on screen (KMS_NONE before the first present) */
	uint32_t pending;   /* queued flip's buffer */
	uint64_t shown;
};

/* >>probe: copy libdrm's answers into kms_select's tables */

struct probe {
	drmModeResPtr res;
	drmModePlaneResPtr pres;
	drmModeConnectorPtr *conn;
	drmModeEncoderPtr *enc;
	drmModePlanePtr *plane;
	struct kms_tables t;
};

static void
probe_free(struct probe *p)
{
	for (uint32_t i = 0; p->conn && i < p->t.connector_count; i++)
		drmModeFreeConnector(p->conn[i]);
	for (uint32_t i = 0; p->enc && i < p->t.encoder_count; i++)
		drmModeFreeEncoder(p->enc[i]);
	for (uint32_t i = 0; p->plane && i < p->t.plane_count; i++)
		drmModeFreePlane(p->plane[i]);
	if (p->pres)
		drmModeFreePlaneResources(p->pres);
	if (p->res)
		drmModeFreeResources(p->res);
	memset(p, 0, sizeof(*p));
}

/* Fills p from the device (tables in the arena: the caller's temp scope).
 * Connectors or encoders that vanish meanwhile are left out. -1: not KMS. */
static int
probe(arena *a, int fd, struct probe *p)
{
	memset(p, 0, sizeof(*p));
	p->res = drmModeGetResources(fd);
	if (p->res == NULL)
		return -1;
	drmModeResPtr r = p->res;
	uint32_t nconn = (uint32_t)(r->count_connectors > 0 ? r->count_connectors : 0);
	uint32_t nenc = (uint32_t)(r->count_encoders > 0 ? r->count_encoders : 0);
	uint32_t ncrtc = (uint32_t)(r->count_crtcs > 0 ? r->count_crtcs : 0);
	p->conn = arena_push(a, drmModeConnectorPtr, nconn + 1);
	p->enc = arena_push(a, drmModeEncoderPtr, nenc + 1);
	struct kms_connector_info *ci = arena_push(a, struct kms_connector_info, nconn + 1);
	struct kms_encoder_info *ei = arena_push(a, struct kms_encoder_info, nenc + 1);
	p->t.crtcs = r->crtcs;
	p->t.crtc_count = ncrtc;
	p->t.connectors = ci;
	p->t.encoders = ei;

	for (uint32_t i = 0; i < nconn; i++) {
		drmModeConnectorPtr c = drmModeGetConnector(fd, r->connectors[i]);
		if (c == NULL)
			continue;
		uint32_t n = p->t.connector_count++;
		p->conn[n] = c;
		uint32_t nm = (uint32_t)(c->count_modes > 0 ? c->count_modes : 0);
		struct kms_mode_info *m = arena_push(a, struct kms_mode_info, nm + 1);
		for (uint32_t j = 0; j < nm; j++) {
			m[j].width = c->modes[j].hdisplay;
			m[j].height = c->modes[j].vdisplay;
			m[j].refresh = c->modes[j].vrefresh;
			m[j].preferred = (c->modes[j].type & DRM_MODE_TYPE_PREFERRED) ? 1u : 0u;
		}
		ci[n].id = c->connector_id;
		ci[n].type = c->connector_type;
		ci[n].type_id = c->connector_type_id;
		ci[n].connection = (uint32_t)c->connection;
		ci[n].encoder_id = c->encoder_id;
		ci[n].modes = m;
		ci[n].mode_count = nm;
		ci[n].encoders = c->encoders;
		ci[n].encoder_count = (uint32_t)(c->count_encoders > 0 ? c->count_encoders : 0);
	}
	for (uint32_t i = 0; i < nenc; i++) {
		drmModeEncoderPtr e = drmModeGetEncoder(fd, r->encoders[i]);
		if (e == NULL)
			continue;
		uint32_t n = p->t.encoder_count++;
		p->enc[n] = e;
		ei[n].id = e->encoder_id;
		ei[n].crtc_id = e->crtc_id;
		ei[n].possible_crtcs = e->possible_crtcs;
	}
	p->pres = drmModeGetPlaneResources(fd);
	if (p->pres != NULL) {
		uint32_t np = p->pres->count_planes;
		p->plane = arena_push(a, drmModePlanePtr, np + 1);
		struct kms_plane_info *pi = arena_push(a, struct kms_plane_info, np + 1);
		p->t.planes = pi;
		for (uint32_t i = 0; i < np; i++) {
			drmModePlanePtr pl = drmModeGetPlane(fd, p->pres->planes[i]);
			if (pl == NULL)
				continue;
			uint32_t n = p->t.plane_count++;
			p->plane[n] = pl;
			pi[n].id = pl->plane_id;
			pi[n].possible_crtcs = pl->possible_crtcs;
			pi[n].crtc_id = pl->crtc_id;
			pi[n].type = KMS_PLANE_OVERLAY;
			drmModeObjectPropertiesPtr pr =
				drmModeObjectGetProperties(fd, pl->plane_id, DRM_MODE_OBJECT_PLANE);
			for (uint32_t j = 0; pr && j < pr->count_props; j++) {
				drmModePropertyPtr prop = drmModeGetProperty(fd, pr->props[j]);
				if (prop && strcmp(prop->name, "type") == 0)
					pi[n].type = (uint32_t)pr->prop_values[j];
				drmModeFreeProperty(prop);
			}
			drmModeFreeObjectProperties(pr);
		}
	}
	return 0;
}

/* >>properties */

static uint32_t
prop_id(int fd, uint32_t obj, uint32_t type, const char *name)
{
	uint32_t id = 0;
	drmModeObjectPropertiesPtr pr = drmModeObjectGetProperties(fd, obj, type);
	for (uint32_t j = 0; pr && j < pr->count_props && id == 0; j++) {
		drmModePropertyPtr prop = drmModeGetProperty(fd, pr->props[j]);
		if (prop && strcmp(prop->name, name) == 0)
			id = prop->prop_id;
		drmModeFreeProperty(prop);
	}
	drmModeFreeObjectProperties(pr);
	return id;
}

/* All the properties an atomic modeset needs; -1 if one is missing. */
static int
atomic_props(struct kms *k)
{
	struct kms_props *p = &k->props;
	int fd = k->fd;
	p->conn_crtc_id = prop_id(fd, k->conn_id, DRM_MODE_OBJECT_CONNECTOR, "CRTC_ID");
	p->crtc_mode_id = prop_id(fd, k->crtc_id, DRM_MODE_OBJECT_CRTC, "MODE_ID");
	p->crtc_active = prop_id(fd, k->crtc_id, DRM_MODE_OBJECT_CRTC, "ACTIVE");
	const uint32_t pl = DRM_MODE_OBJECT_PLANE;
	p->plane_fb_id = prop_id(fd, k->plane_id, pl, "FB_ID");
	p->plane_crtc_id = prop_id(fd, k->plane_id, pl, "CRTC_ID");
	p->plane_src_x = prop_id(fd, k->plane_id, pl, "SRC_X");
	p->plane_src_y = prop_id(fd, k->plane_id, pl, "SRC_Y");
	p->plane_src_w = prop_id(fd, k->plane_id, pl, "SRC_W");
	p->plane_src_h = prop_id(fd, k->plane_id, pl, "SRC_H");
	p->plane_crtc_x = prop_id(fd, k->plane_id, pl, "CRTC_X");
	p->plane_crtc_y = prop_id(fd, k->plane_id, pl, "CRTC_Y");
	p->plane_crtc_w = prop_id(fd, k->plane_id, pl, "CRTC_W");
	p->plane_crtc_h = prop_id(fd, k->plane_id, pl, "CRTC_H");
	const uint32_t *all = &p->conn_crtc_id;
	for (size_t i = 0; i < sizeof(*p) / sizeof(uint32_t); i++)
		if (all[i] == 0)
			return -1;
	return 0;
}

/* >>buffers */

static int
alloc_dumb(struct kms *k, uint32_t i, uint32_t w, uint32_t h)
{
	struct drm_mode_create_dumb c = {.width = w, .height = h, .bpp = 32};
	if (drmIoctl(k->fd, DRM_IOCTL_MODE_CREATE_DUMB, &c) != 0)
		return err_fail(FAUST_EXIT_DISPLAY, "%s: cannot create a %ux%u dumb buffer: %s",
				k->path, w, h, strerror(errno));
	k->handle[i] = c.handle;
	k->buf[i].stride = c.pitch;
	struct drm_mode_map_dumb m = {.handle = c.handle};
	if (drmIoctl(k->fd, DRM_IOCTL_MODE_MAP_DUMB, &m) != 0)
		return err_fail(FAUST_EXIT_DISPLAY, "%s: cannot map a dumb buffer: %s", k->path,
				strerror(errno));
	void *p = mmap(NULL, (size_t)c.size, PROT_READ | PROT_WRITE, MAP_SHARED, k->fd,
		       (off_t)m.offset);
	if (p == MAP_FAILED)
		return err_fail(FAUST_EXIT_DISPLAY, "%s: mmap of a dumb buffer: %s", k->path,
				strerror(errno));
	k->buf[i].map = p;
	k->map_size[i] = c.size;
	return 0;
}

/* -1 (quietly) if GBM can not give this card a mapped scanout buffer */
static int
alloc_gbm(struct kms *k, uint32_t i, uint32_t w, uint32_t h)
{
	struct gbm_bo *bo = gbm_bo_create(k->gbm, w, h, GBM_FORMAT_XRGB8888,
					  GBM_BO_USE_SCANOUT | GBM_BO_USE_LINEAR);
	if (bo == NULL)
		return -1;
	uint32_t stride = 0;
	void *data = NULL;
	void *p = gbm_bo_map(bo, 0, 0, w, h, GBM_BO_TRANSFER_READ_WRITE, &stride, &data);
	if (p == NULL || p == MAP_FAILED) {
		gbm_bo_destroy(bo);
		return -1;
	}
	k->bo[i] = bo;
	k->bo_map_data[i] = data;
	k->buf[i].map = p;
	k->handle[i] = gbm_bo_get_handle(bo).u32;
	/* the map's stride is what CPU writes must use; the bo's goes to AddFB2 */
	k->buf[i].stride = stride;
	return 0;
}

static void
free_buffers(struct kms *k)
{
	for (uint32_t i = 0; i < KMS_BUFFERS_MAX; i++) {
		if (k->fb_id[i])
			drmModeRmFB(k->fd, k->fb_id[i]);
		k->fb_id[i] = 0;
		if (k->buf[i].dmabuf_fd >= 0)
			close(k->buf[i].dmabuf_fd);
		k->buf[i].dmabuf_fd = -1;
		if (k->bo[i]) {
			gbm_bo_unmap(k->bo[i], k->bo_map_data[i]);
			gbm_bo_destroy(k->bo[i]);
			k->bo[i] = NULL;
		} else if (k->buf[i].map) {
			munmap(k->buf[i].map, (size_t)k->map_size[i]);
			struct drm_mode_destroy_dumb d = {.handle = k->handle[i]};
			drmIoctl(k->fd, DRM_IOCTL_MODE_DESTROY_DUMB, &d);
		}
		k->buf[i].map = NULL;
	}
	if (k->gbm)
		gbm_device_destroy(k->gbm);
	k->gbm = NULL;
}

static int
alloc_buffers(struct kms *k)
{
	uint32_t w = k->mode.hdisplay, h = k->mode.vdisplay;
	const char *force = getenv("FAUST_KMS_ALLOC");
	int try_gbm = !(force && strcmp(force, "dumb") == 0);
	int need_gbm = force && strcmp(force, "gbm") == 0;
	k->alloc = KMS_ALLOC_DUMB;
	if (try_gbm) {
		k->gbm = gbm_create_device(k->fd);
		int ok = k->gbm != NULL;
		for (uint32_t i = 0; ok && i < k->count; i++)
			ok = alloc_gbm(k, i, w, h) == 0;
		if (ok) {
			k->alloc = KMS_ALLOC_GBM;
		} else {
			free_buffers(k);
			if (need_gbm)
				return err_fail(FAUST_EXIT_DISPLAY,
						"%s: GBM cannot allocate mapped scanout buffers "
						"(FAUST_KMS_ALLOC=gbm)",
						k->path);
		}
	}
	for (uint32_t i = 0; k->alloc == KMS_ALLOC_DUMB && i < k->count; i++)
		TRY(alloc_dumb(k, i, w, h));

	k->prime = 1;
	for (uint32_t i = 0; i < k->count; i++) {
		struct kms_buffer *b = &k->buf[i];
		b->width = w;
		b->height = h;
		b->drm_format = DRM_FORMAT_XRGB8888;
		uint32_t pitch = k->alloc == KMS_ALLOC_GBM ? gbm_bo_get_stride(k->bo[i]) : b->stride;
		uint32_t handles[4] = {k->handle[i]}, pitches[4] = {pitch}, offsets[4] = {0};
		if (drmModeAddFB2(k->fd, w, h, DRM_FORMAT_XRGB8888, handles, pitches, offsets,
				  &k->fb_id[i], 0) != 0)
			return err_fail(FAUST_EXIT_DISPLAY, "%s: cannot add a %ux%u XRGB8888 framebuffer: %s",
					k->path, w, h, strerror(errno));
		int fd = -1;
		if (drmPrimeHandleToFD(k->fd, k->handle[i], DRM_CLOEXEC | DRM_RDWR, &fd) != 0)
			fd = -1;
		b->dmabuf_fd = fd;
		if (fd < 0)
			k->prime = 0;
		/* black, not whatever the allocator left */
		memset(b->map, 0, (size_t)b->stride * h);
	}
	return 0;
}

/* >>open */

static int
open_card(const char *path)
{
	return open(path, O_RDWR | O_CLOEXEC);
}

/* Does the card at path have the wanted connector, connected? */
static int
card_has_display(arena *a, const char *path, const char *connector)
{
	int fd = open_card(path);
	if (fd < 0)
		return 0;
	arena_temp t = arena_temp_begin(a);
	struct probe p;
	int ok = 0;
	if (probe(a, fd, &p) == 0) {
		uint32_t c = kms_find_connector(&p.t, connector);
		ok = c != KMS_NONE && p.t.connectors[c].connection == KMS_CONNECTED;
	}
	probe_free(&p);
	arena_temp_end(t);
	close(fd);
	return ok;
}

/* Sets k->path: the named card, or the first with a connected display
 * (else the first card, so kms_select says what is wrong with it). */
static int
find_card(arena *a, const struct kms_options *o, struct kms *k)
{
	if (o->card != NULL) {
		if (strchr(o->card, '/'))
			snprintf(k->path, sizeof(k->path), "%s", o->card);
		else
			snprintf(k->path, sizeof(k->path), "/dev/dri/%s", o->card);
		return 0;
	}
	int first = -1;
	for (int i = 0; i < KMS_CARDS_MAX; i++) {
		char path[48];
		snprintf(path, sizeof(path), "/dev/dri/card%d", i);
		if (access(path, F_OK) != 0)
			continue;
		if (first < 0)
			first = i;
		if (card_has_display(a, path, o->connector)) {
			snprintf(k->path, sizeof(k->path), "%s", path);
			return 0;
		}
	}
	if (first < 0)
		return err_fail(FAUST_EXIT_DISPLAY,
				"no DRM device (/dev/dri/card* missing); use --present headless");
	snprintf(k->path, sizeof(k->path), "/dev/dri/card%d", first);
	return 0;
}

static int
open_and_select(arena *a, const struct kms_options *o, struct kms *k)
{
	k->fd = open_card(k->path);
	if (k->fd < 0)
		return err_fail(FAUST_EXIT_DISPLAY, "cannot open %s: %s; use --present headless",
				k->path, strerror(errno));
	const char *slash = strrchr(k->path, '/');
	snprintf(k->card, sizeof(k->card), "%s", slash ? slash + 1 : k->path);
	/* the first opener is master already; SetMaster covers a dropped one */
	if (drmSetMaster(k->fd) != 0 && !drmIsMaster(k->fd))
		return err_fail(FAUST_EXIT_DISPLAY,
				"cannot become DRM master on %s (a display server runs?): %s; "
				"use --present headless",
				k->path, strerror(errno));
	drmSetClientCap(k->fd, DRM_CLIENT_CAP_UNIVERSAL_PLANES, 1);
	const char *legacy = getenv("FAUST_KMS_LEGACY");
	k->atomic = !(legacy && strcmp(legacy, "1") == 0) &&
		    drmSetClientCap(k->fd, DRM_CLIENT_CAP_ATOMIC, 1) == 0;

	arena_temp t = arena_temp_begin(a);
	struct probe p;
	if (probe(a, k->fd, &p) != 0) {
		arena_temp_end(t);
		return err_fail(FAUST_EXIT_DISPLAY, "%s is not a KMS device; use --present headless",
				k->path);
	}
	struct kms_choice c;
	int st = kms_select(&p.t, k->path, o->connector, o->mode, &c);
	if (st == 0) {
		drmModeConnectorPtr conn = p.conn[c.connector];
		k->conn_id = conn->connector_id;
		kms_connector_name(conn->connector_type, conn->connector_type_id, k->conn_name,
				   sizeof(k->conn_name));
		k->mode = conn->modes[c.mode];
		k->crtc_id = p.t.crtcs[c.crtc];
		k->plane_id = c.plane != KMS_NONE && p.t.planes ? p.t.planes[c.plane].id : 0;
	}
	probe_free(&p);
	arena_temp_end(t);
	return st;
}

int
kms_open(arena *a, const struct kms_options *o, struct kms **out)
{
	*out = NULL;
	if (o->buffers < 2 || o->buffers > KMS_BUFFERS_MAX)
		return err_fail(FAUST_EXIT_USAGE, "KMS buffers: %u, want 2 or 3", o->buffers);
	struct kms *k = arena_push(a, struct kms, 1);
	k->fd = -1;
	k->count = o->buffers;
	k->front = KMS_NONE;
	k->pending = KMS_NONE;
	for (uint32_t i = 0; i < KMS_BUFFERS_MAX; i++)
		k->buf[i].dmabuf_fd = -1;

	int st = find_card(a, o, k);
	if (st == 0)
		st = open_and_select(a, o, k);
	if (st == 0) {
		drmModeCrtcPtr crtc = drmModeGetCrtc(k->fd, k->crtc_id);
		if (crtc != NULL) {
			k->saved_valid = 1;
			k->saved_mode = crtc->mode;
			k->saved_mode_valid = (uint32_t)crtc->mode_valid;
			k->saved_fb = crtc->buffer_id;
			k->saved_x = crtc->x;
			k->saved_y = crtc->y;
			drmModeFreeCrtc(crtc);
		}
		if (k->atomic && (k->plane_id == 0 || atomic_props(k) != 0))
			k->atomic = 0;
		st = alloc_buffers(k);
	}
	if (st != 0) {
		free_buffers(k);
		if (k->fd >= 0) {
			drmDropMaster(k->fd);
			close(k->fd);
		}
		k->fd = -1;
		return st;
	}
	*out = k;
	return 0;
}

/* >>present */

static void
on_flip(int fd, unsigned int seq, unsigned int sec, unsigned int usec, void *data)
{
	(void)fd;
	(void)seq;
	(void)sec;
	(void)usec;
	struct kms *k = data;
	k->flip_pending = 0;
	k->front = k->pending;
	k->pending = KMS_NONE;
	k->shown++;
}

/* Waits for the queued flip's event. 0, or FAUST_EXIT_DISPLAY on timeout. */
static int
wait_flip(struct kms *k)
{
	drmEventContext ev = {.version = 2, .page_flip_handler = on_flip};
	while (k->flip_pending) {
		struct pollfd pfd = {.fd = k->fd, .events = POLLIN};
		int r = poll(&pfd, 1, KMS_FLIP_TIMEOUT_MS);
		if (r < 0 && errno == EINTR)
			continue;
		if (r <= 0) {
			/* the event is lost to us: forget it rather than wait forever */
			k->flip_pending = 0;
			k->pending = KMS_NONE;
			return err_fail(FAUST_EXIT_DISPLAY, "%s %s: no page-flip event within %d ms",
					k->card, k->conn_name, KMS_FLIP_TIMEOUT_MS);
		}
		if (drmHandleEvent(k->fd, &ev) != 0)
			return err_fail(FAUST_EXIT_DISPLAY, "%s: reading DRM events: %s", k->card,
					strerror(errno));
	}
	return 0;
}

static int
modeset_atomic(struct kms *k, uint32_t i)
{
	const struct kms_props *p = &k->props;
	if (k->mode_blob == 0 &&
	    drmModeCreatePropertyBlob(k->fd, &k->mode, sizeof(k->mode), &k->mode_blob) != 0)
		return -1;
	drmModeAtomicReqPtr req = drmModeAtomicAlloc();
	if (req == NULL)
		return -1;
	uint64_t w = k->mode.hdisplay, h = k->mode.vdisplay;
	int ok = drmModeAtomicAddProperty(req, k->conn_id, p->conn_crtc_id, k->crtc_id) >= 0 &&
		 drmModeAtomicAddProperty(req, k->crtc_id, p->crtc_mode_id, k->mode_blob) >= 0 &&
		 drmModeAtomicAddProperty(req, k->crtc_id, p->crtc_active, 1) >= 0 &&
		 drmModeAtomicAddProperty(req, k->plane_id, p->plane_fb_id, k->fb_id[i]) >= 0 &&
		 drmModeAtomicAddProperty(req, k->plane_id, p->plane_crtc_id, k->crtc_id) >= 0 &&
		 drmModeAtomicAddProperty(req, k->plane_id, p->plane_src_x, 0) >= 0 &&
		 drmModeAtomicAddProperty(req, k->plane_id, p->plane_src_y, 0) >= 0 &&
		 drmModeAtomicAddProperty(req, k->plane_id, p->plane_src_w, w << 16) >= 0 &&
		 drmModeAtomicAddProperty(req, k->plane_id, p->plane_src_h, h << 16) >= 0 &&
		 drmModeAtomicAddProperty(req, k->plane_id, p->plane_crtc_x, 0) >= 0 &&
		 drmModeAtomicAddProperty(req, k->plane_id, p->plane_crtc_y, 0) >= 0 &&
		 drmModeAtomicAddProperty(req, k->plane_id, p->plane_crtc_w, w) >= 0 &&
		 drmModeAtomicAddProperty(req, k->plane_id, p->plane_crtc_h, h) >= 0;
	if (ok)
		ok = drmModeAtomicCommit(k->fd, req, DRM_MODE_ATOMIC_ALLOW_MODESET, NULL) == 0;
	drmModeAtomicFree(req);
	return ok ? 0 : -1;
}

static int
display_lost(struct kms *k, const char *what, int e)
{
	if (!k->lost)
		err_fail(FAUST_EXIT_DISPLAY, "%s %s: %s failed (%s); display lost, will retry",
			 k->card, k->conn_name, what, strerror(e));
	k->lost = 1;
	k->modeset_done = 0;
	return KMS_DISPLAY_LOST;
}

int
kms_present(struct kms *k, uint32_t i)
{
	if (i >= k->count)
		return err_fail(FAUST_EXIT_DISPLAY, "kms_present: buffer %u of %u", i, k->count);
	if (!k->modeset_done) {
		TRY(wait_flip(k));
		int done = k->atomic && modeset_atomic(k, i) == 0;
		if (!done && k->atomic)
			k->atomic = 0; /* the driver refused it: legacy from now on */
		if (!done && drmModeSetCrtc(k->fd, k->crtc_id, k->fb_id[i], 0, 0, &k->conn_id, 1,
					    &k->mode) != 0)
			return display_lost(k, "modeset", errno);
		k->modeset_done = 1;
		k->lost = 0;
		k->front = i;
		k->shown++;
		return 0;
	}
	/* pacing: one flip in flight at a time */
	TRY(wait_flip(k));
	if (i == k->front)
		return 0; /* already on screen; a flip to it would be a no-op anyway */
	int r = drmModePageFlip(k->fd, k->crtc_id, k->fb_id[i], DRM_MODE_PAGE_FLIP_EVENT, k);
	if (r != 0 && errno == EBUSY) {
		/* a flip we did not queue (another master's) is still in flight */
		usleep(20000);
		r = drmModePageFlip(k->fd, k->crtc_id, k->fb_id[i], DRM_MODE_PAGE_FLIP_EVENT, k);
	}
	if (r != 0)
		return display_lost(k, "page flip", errno);
	k->flip_pending = 1;
	k->pending = i;
	return 0;
}

int
kms_wait(struct kms *k)
{
	return wait_flip(k);
}

uint32_t
kms_next_buffer(struct kms *k)
{
	for (;;) {
		for (uint32_t j = 1; j <= k->count; j++) {
			uint32_t c = k->front == KMS_NONE ? j - 1 : (k->front + j) % k->count;
			if (c != k->front && c != k->pending)
				return c;
		}
		/* 2 buffers, one on screen, one queued: the queued one lands first */
		if (wait_flip(k) != 0)
			return (k->front + 1) % k->count;
	}
}

int
kms_check_display(struct kms *k)
{
	/* shown: the state as the kernel last saw it (no probe: a DDC read can
	 * take tens of ms); lost: probe, for drivers that poll for hotplug */
	drmModeConnectorPtr c = k->lost ? drmModeGetConnector(k->fd, k->conn_id)
					: drmModeGetConnectorCurrent(k->fd, k->conn_id);
	int connected = c != NULL && c->connection == DRM_MODE_CONNECTED;
	if (c)
		drmModeFreeConnector(c);
	if (!connected) {
		if (!k->lost)
			err_fail(FAUST_EXIT_DISPLAY, "%s %s: display disconnected, will retry", k->card,
				 k->conn_name);
		k->lost = 1;
		k->modeset_done = 0;
		return KMS_DISPLAY_LOST;
	}
	if (k->lost)
		k->modeset_done = 0; /* back: set the mode again on the next present */
	return 0;
}

/* >>info */

void
kms_describe(const struct kms *k, char *buf, size_t cap)
{
	snprintf(buf, cap, "%s %s %ux%u@%u %s x%u%s %s", k->card, k->conn_name, k->mode.hdisplay,
		 k->mode.vdisplay, k->mode.vrefresh, k->alloc == KMS_ALLOC_GBM ? "gbm" : "dumb",
		 k->count, k->prime ? " prime" : "", k->atomic ? "atomic" : "legacy");
}

uint32_t
kms_buffer_count(const struct kms *k)
{
	return k->count;
}

const struct kms_buffer *
kms_get_buffer(const struct kms *k, uint32_t i)
{
	return i < k->count ? &k->buf[i] : NULL;
}

uint64_t
kms_frames_shown(const struct kms *k)
{
	return k->shown;
}

void
kms_close(struct kms *k)
{
	if (k == NULL || k->fd < 0)
		return;
	if (k->flip_pending)
		(void)wait_flip(k);
	/* before RmFB: removing the fb on screen would switch the CRTC off */
	if (k->modeset_done && k->saved_valid) {
		if (k->saved_mode_valid && k->saved_fb != 0)
			drmModeSetCrtc(k->fd, k->crtc_id, k->saved_fb, k->saved_x, k->saved_y,
				       &k->conn_id, 1, &k->saved_mode);
		else
			drmModeSetCrtc(k->fd, k->crtc_id, 0, 0, 0, NULL, 0, NULL);
	}
	free_buffers(k);
	if (k->mode_blob)
		drmModeDestroyPropertyBlob(k->fd, k->mode_blob);
	drmDropMaster(k->fd);
	close(k->fd);
	k->fd = -1;
}
