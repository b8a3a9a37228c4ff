/* kms_select.h: choose connector, mode, encoder/CRTC and primary plane.
 *
 * Pure functions over plain tables that mirror what libdrm returns
 * (drmModeRes, drmModeConnector, drmModeEncoder, drmModePlane), so the rules
 * are unit-tested against fake tables (tests/unit/test_kms_select.c) and
 * kms.c only copies libdrm's answers in.
 *
 * Rules:
 *   connector  the one named ("HDMI-A-1", the kernel's naming: type name and
 *              type index), else the first connected one
 *   mode       the preferred mode (else the first listed), or WxH (preferred
 *              among those, else the highest refresh), or WxH@Hz (closest refresh)
 *   CRTC       reachable through one of the connector's encoders; the one the
 *              connector drives now if any, else the lowest possible_crtcs bit
 *              of the first encoder that has one
 *   plane      the primary plane whose possible_crtcs holds that CRTC (the one
 *              on it now first); KMS_NONE when the table lists no planes
 *
 * Sentinels, one per type: object ids use 0 for "none" (the kernel's own:
 * connector->encoder_id == 0 means no encoder); indices into these tables use
 * KMS_NONE (UINT32_MAX). Nothing here returns -1.
 * Does not: call libdrm, allocate, or keep pointers past a call.
 */
#ifndef FAUST_KMS_SELECT_H
#define FAUST_KMS_SELECT_H

#include <stddef.h>
#include <stdint.h>

#define KMS_NONE UINT32_MAX /* no index */

/* drmModeConnection's values */
enum kms_connection {
	KMS_CONNECTED = 1,
	KMS_DISCONNECTED = 2,
	KMS_CONNECTION_UNKNOWN = 3,
};

/* DRM_PLANE_TYPE_* values */
enum kms_plane_type {
	KMS_PLANE_OVERLAY = 0,
	KMS_PLANE_PRIMARY = 1,
	KMS_PLANE_CURSOR = 2,
};

struct kms_mode_info {
	uint32_t width, height; /* hdisplay, vdisplay */
	uint32_t refresh;       /* vrefresh, Hz */
	uint32_t preferred;     /* DRM_MODE_TYPE_PREFERRED set: 1 */
};

struct kms_connector_info {
	uint32_t id;
	uint32_t type;       /* DRM_MODE_CONNECTOR_*: 11 is HDMI-A */
	uint32_t type_id;    /* connector_type_id: the 1 of HDMI-A-1 */
	uint32_t connection; /* enum kms_connection */
	uint32_t encoder_id; /* current encoder; 0: none */
	const struct kms_mode_info *modes;
	uint32_t mode_count;
	const uint32_t *encoders; /* ids of the encoders it can use */
	uint32_t encoder_count;
};

struct kms_encoder_info {
	uint32_t id;
	uint32_t crtc_id;        /* current CRTC; 0: none */
	uint32_t possible_crtcs; /* bit i: crtcs[i] of kms_tables */
};

struct kms_plane_info {
	uint32_t id;
	uint32_t type;           /* enum kms_plane_type */
	uint32_t possible_crtcs; /* bit i: crtcs[i] */
	uint32_t crtc_id;        /* current CRTC; 0: none */
};

struct kms_tables {
	const uint32_t *crtcs; /* CRTC ids in drmModeRes order (possible_crtcs bits) */
	uint32_t crtc_count;
	const struct kms_connector_info *connectors;
	uint32_t connector_count;
	const struct kms_encoder_info *encoders;
	uint32_t encoder_count;
	const struct kms_plane_info *planes;
	uint32_t plane_count;
};

/* Indices into the tables (KMS_NONE: plane when there are no planes). */
struct kms_choice {
	uint32_t connector;
	uint32_t mode;    /* into connectors[connector].modes */
	uint32_t encoder; /* into encoders */
	uint32_t crtc;    /* into crtcs */
	uint32_t plane;   /* into planes */
};

/* The kernel's name for a connector: "HDMI-A-1", "Virtual-1", "Unknown-3". */
void kms_connector_name(uint32_t type, uint32_t type_id, char *buf, size_t cap);

/* The connector called name (NULL or "auto": the first connected one),
 * whatever its state; KMS_NONE if none matches. */
uint32_t kms_find_connector(const struct kms_tables *t, const char *name);

/* "WxH" or "WxH@Hz" into w, h, hz (0: not given); -1 if malformed.
 * vk-display reads --display-mode with it too. */
int kms_parse_mode(const char *s, uint32_t *w, uint32_t *h, uint32_t *hz);

/* Appends item to the list "a, b, c" in buf (used: its length, 0 for an
 * empty buf). One that does not fit ends the list with ", ..." ("..."
 * first) where that fits, and every later one is dropped: the list is cut at its last whole
 * entry. The lists in kms_select's and vkd_select's messages. */
void kms_list_add(char *buf, size_t cap, size_t *used, const char *item);

/* Applies all the rules. card names the device in messages ("card0").
 * connector, mode: NULL or "auto"/"preferred" for the defaults. Returns 0, or
 * prints one line (err_fail) and returns FAUST_EXIT_DISPLAY (no connected
 * connector, named one absent or disconnected, no modes, mode not offered:
 * the message lists what is, no CRTC) or FAUST_EXIT_USAGE (mode not WxH[@Hz]). */
int kms_select(const struct kms_tables *t, const char *card, const char *connector,
	       const char *mode, struct kms_choice *out);

#endif
