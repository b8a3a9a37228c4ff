/* dump.h: faust render --view and --dump: the SVGF filter's intermediate
 * buffers on disk.
 *
 * --view NAME writes one buffer of the last frame instead of the final
 * image: PFM floats as they are, or PNG mapped to be visible (see
 * dump_view_help). --dump DIR writes every input and output of the filter
 * for each frame as PFM, DIR/f<frame>_<buffer>.pfm, listed in
 * DIR/index.json (frame, buffer, file, meaning, units).
 * Both need --mode temporal or svgf (raw mode has no G-buffer) and turn on
 * the renderer's SVGF readback (render_options.svgf_readback). With
 * --split-lighting, --dump writes the per-channel buffers twice (the
 * indirect channel's as <buffer>_indirect) and --view shows channel 0's.
 * Does not: create DIR (it must exist) or read anything back.
 * Lifetime: dump_prepare before renderer_create, dump_frame after each
 * renderer_frame, dump_write_view at the end, dump_finish always.
 */
#ifndef FAUST_DUMP_H
#define FAUST_DUMP_H

#include "json.h"
#include "mem.h"
#include "outfile.h"
#include "renderer.h"

#include <stdio.h>

enum dump_view {
	DUMP_VIEW_NONE,
	DUMP_VIEW_MOTION,
	DUMP_VIEW_DEPTH,
	DUMP_VIEW_NORMAL,
	DUMP_VIEW_ID,
	DUMP_VIEW_ALBEDO,
	DUMP_VIEW_VARIANCE,
	DUMP_VIEW_HISTORY,
	DUMP_VIEW_ITERATION,
	DUMP_VIEW_TAA,
};

struct dump {
	uint32_t view;      /* enum dump_view */
	uint32_t iteration; /* DUMP_VIEW_ITERATION: K, 1-based */
	const char *dir;    /* NULL: no --dump */
	struct outfile index; /* DIR/index.json, written atomically at dump_finish */
	struct json_writer json; /* into index */
};

/* The most permanent-arena bytes a pixel takes while --dump or --view
 * writes (an image, a scratch image, the RGB copy, a buffer's decoding). */
#define DUMP_HOST_BYTES_PER_PIXEL 64

/* What --help says about --view's PNG mapping. */
extern const char dump_view_help[];

/* Parses view (NULL: none) and checks dir against o; turns on o's readback.
 * Returns 0 or FAUST_EXIT_USAGE after one line. */
int dump_prepare(struct dump *d, const char *view, const char *dir, struct render_options *o);
/* Bytes of the permanent arena that d's writes push at width x height (0
 * without --view and --dump): what the host plan adds for them. */
size_t dump_host_bytes(const struct dump *d, uint32_t width, uint32_t height);
/* --dump: writes frame's buffers (the renderer's last frame). No-op without dir. */
int dump_frame(struct dump *d, struct renderer *r, struct mem *m, uint32_t frame);
/* --view: writes the chosen buffer of the last frame to path (.pfm or .png). */
int dump_write_view(struct dump *d, struct renderer *r, struct mem *m, const char *path);
/* Commits index.json, listing every frame whose files were all written
 * (after a failure or a stop too: those files are complete). Returns 0 or
 * FAUST_EXIT_IO. */
int dump_finish(struct dump *d);

/* Image (a gpumem id, r->o.width x height, any of the G-buffer's and the
 * filter's formats) of the last frame into out (w*h*4 floats: normals
 * decoded to xyz, ids and one-channel images in x); needs svgf readback or
 * the test hook. */
int dump_read_image(struct renderer *r, uint32_t image, float *out);
/* The last frame's G-buffer in two w*h*4 float images: dm = linear depth,
 * its fwidth, motion x, y (px); ni = the normal as the filter decoded it
 * (0 for sky), instance + 1. Needs a temporal or svgf mode with readback
 * or the test hook. */
int dump_read_gbuffer(struct renderer *r, float *dm, float *ni);
/* The last frame's moments of channel c in one w*h*4 float image: mean
 * luminance, its variance (the moments; where they hold the variance
 * alone, the mean is the colour history's luminance, as the shaders take
 * it), history length (the colour history's alpha), 0.
 * Needs what dump_read_gbuffer needs. */
int dump_read_moments(struct renderer *r, uint32_t c, float *out);

#endif
