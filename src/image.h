/* image.h: PNG and PFM files in and out.
 *
 * PNG goes through libpng, whose every allocation (png_struct, zlib state,
 * row buffers) comes from the given TLSF heap, scope HEAP_SCOPE_OTHER, so
 * libpng never calls libc malloc. PFM (Portable Float Map) is written and
 * read by hand: colour "PF", little-endian (scale -1.0), rows stored bottom
 * to top as the format says. In memory every image here is row-major, top
 * row first.
 *
 * Does not: convert colour spaces (PNG bytes and PFM floats are passed
 * through as they are), keep files open, or allocate from libc.
 * Lifetime: pixels that a read returns live in the arena it was given; on
 * failure nothing stays pushed there. Libpng's heap blocks are all freed
 * before a call returns.
 *
 * Errors: 0 on success, else one line was printed and the code returned is
 * FAUST_EXIT_IO (open/read/write failed: with strerror), FAUST_EXIT_INPUT
 * (a malformed or truncated file, an absurd size: "path: what is wrong"), or
 * FAUST_EXIT_MEMORY (the heap or arena is too small).
 */
#ifndef FAUST_IMAGE_H
#define FAUST_IMAGE_H

#include "arena.h"
#include "heap.h"

#include <stdint.h>

/* Largest width or height accepted from a file. */
#define IMAGE_MAX_DIM 32768u

/* Writes w x h RGBA8 pixels; stride: bytes from one row to the next (>= 4w). */
int image_write_png(heap *hp, const char *path, const uint8_t *rgba8, uint32_t w, uint32_t h,
		    uint32_t stride);
/* Reads any PNG as RGBA8 (palette, grey, 16-bit and no-alpha are converted;
 * missing alpha reads as 255). *rgba8: 4*w*h bytes, tight rows, in a. */
int image_read_png(heap *hp, arena *a, const char *path, uint8_t **rgba8, uint32_t *w,
		   uint32_t *h);
/* Writes a colour PFM. channels_in: 3 (RGB) or 4 (RGBA, alpha dropped);
 * stride_floats: floats from one row to the next (>= channels_in * w). */
int image_write_pfm(const char *path, const float *rgb_or_rgba, uint32_t w, uint32_t h,
		    uint32_t channels_in, uint32_t stride_floats);
/* Reads a PFM ("PF" colour or "Pf" grey, either byte order) as RGB floats,
 * 3 per pixel, top row first, in a. */
int image_read_pfm(arena *a, const char *path, float **rgb, uint32_t *w, uint32_t *h);

#endif
