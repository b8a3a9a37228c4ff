/* svgf_ref.h: CPU reference kernels of the SVGF temporal blend and one
 * a-trous step, in fp32 like the shaders, for tests that feed the GPU
 * passes random inputs (svgf_temporal.comp, svgf_atrous.comp mirrored line
 * by line; the constants come from shared.h).
 * Images are w*h rgba floats, row-major; one a-trous reference a kernel. Does not: the variance pass or
 * remodulation. Tests only (libc allowed).
 */
#ifndef FAUST_SVGF_REF_H
#define FAUST_SVGF_REF_H

#include "svgf.h"

#include <stdbool.h>
#include <stdint.h>

struct svgf_ref_gbuf {
	const float *dm; /* x linear depth, y fwidth(depth), zw motion to the previous frame (px) */
	const float *ni; /* xyz normal, w instance id + 1 (0 = sky) */
};

/* out: rgb colour, a variance; mom: x mean luminance, y variance, z history length */
void svgf_ref_temporal(uint32_t w, uint32_t h, const float *radiance, struct svgf_ref_gbuf cur,
		       struct svgf_ref_gbuf prev, const float *hist_prev, const float *mom_prev, bool history,
		       float color_alpha, float moments_alpha, float *out, float *mom);
/* One a-trous iteration of kernel k (svgf.h's svgf_kernels[]) at tap
 * spacing step: in (rgb, a variance) to out. */
void svgf_ref_atrous(uint32_t w, uint32_t h, const float *in, struct svgf_ref_gbuf cur, int step,
		     const struct svgf_kernel_desc *k, float *out);

#endif
