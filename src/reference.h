/* reference.h: faust reference: one frame accumulated to N samples per pixel.
 *
 * Frame K's time is rendered over and over with the renderer's compensated
 * (Kahan) accumulation, in chunks of up to REFERENCE_CHUNK_SPP samples per
 * frame, until N samples per pixel are in; the linear mean is written as a
 * PFM, and next to it F.pfm.json with the settings (scene, frame, size, spp,
 * bounces, nee, seed, device, date), so a sweep can tell whether a cached
 * reference fits. A progress bar with ETA goes to stderr when it is a
 * terminal. The renderer runs in raw mode whatever --mode says.
 * Does not: denoise, or compare images (accuracy.h does).
 * Lifetime: everything it pushes on the permanent arena is released before
 * it returns.
 */
#ifndef FAUST_REFERENCE_H
#define FAUST_REFERENCE_H

#include "cli.h"

#define REFERENCE_CHUNK_SPP 64u   /* samples per frame: large frames, few submits */
#define REFERENCE_DEFAULT_SPP 1024u

struct reference_options {
	const char *scene_name;   /* for the sidecar: the --scene spec, or "builtin:cornell" */
	uint32_t frame;           /* K: time = K * time_step */
	uint32_t spp;             /* total samples per pixel */
	const char *out;          /* F.pfm; the sidecar is F.pfm.json */
	bool progress;            /* progress bar on stderr */
};

/* Renders s with o (width, height, bounces, nee, seed, russian_roulette;
 * spp, mode and accumulation are set here) to ro->spp samples per pixel and
 * writes ro->out and its sidecar. */
int reference_render(struct gpu *g, struct mem *m, const struct scene *s, const struct render_options *o,
		     const struct reference_options *ro);
/* Whether pfm's sidecar says it is frame `frame` of scene_name at o's
 * size and bounces, box-filtered, to at least min_spp samples (a cache's
 * test: its seed, any converged one, is not part of it; a sidecar that is
 * not strict JSON is reported and does not fit). Pushes nothing that
 * outlives it. */
bool reference_fits(arena *a, const char *pfm, const char *scene_name, uint32_t frame,
		    const struct render_options *o, uint32_t min_spp);
/* faust reference */
int reference_run(struct cli *c, struct mem *m, struct gpu *g);

#endif
