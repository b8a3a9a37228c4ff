/* kms_select.c: the KMS selection rules over plain tables (see kms_select.h). */
#include "kms_select.h"

#include "err.h"

#include <stdio.h>
#include <string.h>

/* The kernel's drm_connector_enum_list (drivers/gpu/drm/drm_connector.c),
 * indexed by DRM_MODE_CONNECTOR_*. */
static const char *const connector_type_names[] = {
	"Unknown", "VGA", "DVI-I", "DVI-D", "DVI-A", "Composite", "SVIDEO",
	"LVDS", "Component", "DIN", "DP", "HDMI-A", "HDMI-B", "TV", "eDP",
	"Virtual", "DSI", "DPI", "Writeback", "SPI", "USB",
};

void
kms_connector_name(uint32_t type, uint32_t type_id, char *buf, size_t cap)
{
	const char *n = type < ARRAY_SIZE(connector_type_names) ? connector_type_names[type]
								: "Unknown";
	snprintf(buf, cap, "%s-%u", n, type_id);
}

static int
is_auto(const char *s)
{
	return s == NULL || s[0] == '\0' || strcmp(s, "auto") == 0;
}

uint32_t
kms_find_connector(const struct kms_tables *t, const char *name)
{
	for (uint32_t i = 0; i < t->connector_count; i++) {
		const struct kms_connector_info *c = &t->connectors[i];
		if (is_auto(name)) {
			if (c->connection == KMS_CONNECTED)
				return i;
			continue;
		}
		char n[48];
		kms_connector_name(c->type, c->type_id, n, sizeof(n));
		if (strcmp(n, name) == 0)
			return i;
	}
	return KMS_NONE;
}

int
kms_parse_mode(const char *s, uint32_t *w, uint32_t *h, uint32_t *hz)
{
	uint32_t v[3] = {0, 0, 0};
	uint32_t i = 0;
	const char *c = s;
	for (;;) {
		if (*c < '0' || *c > '9')
			return -1;
		while (*c >= '0' && *c <= '9') {
			if (v[i] > 100000u)
				return -1;
			v[i] = v[i] * 10u + (uint32_t)(*c - '0');
			c++;
		}
		if (*c == '\0')
			break;
		if ((i == 0 && *c == 'x') || (i == 1 && *c == '@')) {
			c++;
			i++;
			continue;
		}
		return -1;
	}
	if (i < 1)
		return -1;
	*w = v[0];
	*h = v[1];
	*hz = v[2];
	return 0;
}

void
kms_list_add(char *buf, size_t cap, size_t *used, const char *item)
{
	if (*used >= cap)
		return; /* cut already */
	if (*used == 0)
		buf[0] = '\0';
	int n = snprintf(buf + *used, cap - *used, "%s%s", *used ? ", " : "", item);
	if (n >= 0 && (size_t)n < cap - *used) {
		*used += (size_t)n;
		return;
	}
	buf[*used] = '\0';
	const char *cut = *used ? ", ..." : "...";
	if (cap - *used > strlen(cut))
		snprintf(buf + *used, cap - *used, "%s", cut);
	*used = cap;
}

static void
list_modes(const struct kms_connector_info *c, char *buf, size_t cap)
{
	size_t used = 0;
	buf[0] = '\0';
	for (uint32_t i = 0; i < c->mode_count; i++) {
		const struct kms_mode_info *m = &c->modes[i];
		char text[48];
		snprintf(text, sizeof(text), "%ux%u@%u%s", m->width, m->height, m->refresh,
			 m->preferred ? " (preferred)" : "");
		kms_list_add(buf, cap, &used, text);
	}
}

static uint32_t
pick_mode(const struct kms_connector_info *c, uint32_t w, uint32_t h, uint32_t hz)
{
	uint32_t best = KMS_NONE;
	for (uint32_t i = 0; i < c->mode_count; i++) {
		const struct kms_mode_info *m = &c->modes[i];
		if (w == 0) { /* preferred */
			if (m->preferred)
				return i;
			continue;
		}
		if (m->width != w || m->height != h)
			continue;
		if (best == KMS_NONE) {
			best = i;
			continue;
		}
		const struct kms_mode_info *b = &c->modes[best];
		if (hz != 0) {
			uint32_t db = b->refresh > hz ? b->refresh - hz : hz - b->refresh;
			uint32_t dm = m->refresh > hz ? m->refresh - hz : hz - m->refresh;
			if (dm < db || (dm == db && m->preferred && !b->preferred))
				best = i;
		} else if (!b->preferred && (m->preferred || m->refresh > b->refresh)) {
			best = i;
		}
	}
	/* no mode flagged preferred: the kernel lists the best one first */
	if (w == 0 && c->mode_count > 0)
		return 0;
	return best;
}

static uint32_t
find_encoder(const struct kms_tables *t, uint32_t id)
{
	for (uint32_t i = 0; i < t->encoder_count; i++)
		if (t->encoders[i].id == id)
			return i;
	return KMS_NONE;
}

static uint32_t
find_crtc(const struct kms_tables *t, uint32_t id)
{
	for (uint32_t i = 0; i < t->crtc_count && i < 32; i++)
		if (t->crtcs[i] == id)
			return i;
	return KMS_NONE;
}

/* Sets *enc and *crtc (indices); -1 if no encoder reaches a CRTC. */
static int
pick_crtc(const struct kms_tables *t, const struct kms_connector_info *c, uint32_t *enc,
	  uint32_t *crtc)
{
	/* the connector's current route first: no need to move the CRTC */
	if (c->encoder_id != 0) {
		uint32_t e = find_encoder(t, c->encoder_id);
		for (uint32_t j = 0; e != KMS_NONE && j < c->encoder_count; j++) {
			if (c->encoders[j] != c->encoder_id || t->encoders[e].crtc_id == 0)
				continue;
			uint32_t k = find_crtc(t, t->encoders[e].crtc_id);
			if (k != KMS_NONE && (t->encoders[e].possible_crtcs & (1u << k))) {
				*enc = e;
				*crtc = k;
				return 0;
			}
		}
	}
	for (uint32_t j = 0; j < c->encoder_count; j++) {
		uint32_t e = find_encoder(t, c->encoders[j]);
		if (e == KMS_NONE)
			continue;
		for (uint32_t k = 0; k < t->crtc_count && k < 32; k++) {
			if (t->encoders[e].possible_crtcs & (1u << k)) {
				*enc = e;
				*crtc = k;
				return 0;
			}
		}
	}
	return -1;
}

static uint32_t
pick_plane(const struct kms_tables *t, uint32_t crtc)
{
	uint32_t best = KMS_NONE;
	for (uint32_t i = 0; i < t->plane_count; i++) {
		const struct kms_plane_info *p = &t->planes[i];
		if (p->type != KMS_PLANE_PRIMARY || !(p->possible_crtcs & (1u << crtc)))
			continue;
		if (p->crtc_id == t->crtcs[crtc])
			return i;
		if (best == KMS_NONE)
			best = i;
	}
	return best;
}

int
kms_select(const struct kms_tables *t, const char *card, const char *connector,
	   const char *mode, struct kms_choice *out)
{
	uint32_t w = 0, h = 0, hz = 0;
	if (mode != NULL && mode[0] != '\0' && strcmp(mode, "preferred") != 0 &&
	    (kms_parse_mode(mode, &w, &h, &hz) != 0 || w == 0 || h == 0))
		return err_fail(FAUST_EXIT_USAGE, "display mode '%s': expected WxH[@Hz] or 'preferred'",
				mode);

	uint32_t ci = kms_find_connector(t, connector);
	if (ci == KMS_NONE) {
		if (is_auto(connector))
			return err_fail(FAUST_EXIT_DISPLAY,
					"no connected display on %s (%u connectors); use --present headless",
					card, t->connector_count);
		char names[256];
		size_t used = 0;
		names[0] = '\0';
		for (uint32_t i = 0; i < t->connector_count; i++) {
			char n[48];
			kms_connector_name(t->connectors[i].type, t->connectors[i].type_id, n,
					   sizeof(n));
			kms_list_add(names, sizeof(names), &used, n);
		}
		return err_fail(FAUST_EXIT_DISPLAY, "connector %s not found on %s (it has: %s)",
				connector, card, t->connector_count ? names : "none");
	}
	const struct kms_connector_info *c = &t->connectors[ci];
	char cname[48];
	kms_connector_name(c->type, c->type_id, cname, sizeof(cname));
	if (c->connection != KMS_CONNECTED)
		return err_fail(FAUST_EXIT_DISPLAY,
				"connector %s on %s is %s; use --present headless", cname, card,
				c->connection == KMS_DISCONNECTED ? "disconnected" : "in an unknown state");
	if (c->mode_count == 0)
		return err_fail(FAUST_EXIT_DISPLAY, "connector %s on %s offers no modes", cname, card);

	uint32_t mi = pick_mode(c, w, h, hz);
	if (mi == KMS_NONE) {
		char modes[384];
		list_modes(c, modes, sizeof(modes));
		return err_fail(FAUST_EXIT_DISPLAY, "mode %s not offered by %s on %s; it offers %s",
				mode, cname, card, modes);
	}
	uint32_t ei = KMS_NONE, crtc = KMS_NONE;
	if (pick_crtc(t, c, &ei, &crtc) != 0)
		return err_fail(FAUST_EXIT_DISPLAY, "no CRTC can drive %s on %s", cname, card);

	out->connector = ci;
	out->mode = mi;
	out->encoder = ei;
	out->crtc = crtc;
	out->plane = pick_plane(t, crtc);
	return 0;
}
