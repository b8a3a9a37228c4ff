// grad_common.glsl: what the tracer and the temporal-gradient passes agree
// on (grad.h): the stratum grid, which pixel of a stratum keeps its sample
// for the next frame, and the key that names a forward-projected sample.
#ifndef GRAD_COMMON_GLSL
#define GRAD_COMMON_GLSL

#include "pt_common.glsl"

uvec2 grad_grid(uvec2 size)
{
	return (size + GRAD_STRATUM - 1u) / GRAD_STRATUM;
}

// The pixel of stratum st whose first sample frame keeps (surface, seed,
// luminance) for the next frame to re-shade: one of the 9, drawn anew each
// frame so every pixel takes its turn; clamped into a partial edge stratum.
uvec2 grad_source_pixel(uvec2 st, uint frame, uint seed, uvec2 size)
{
	uint h = pcg_hash(st.x ^ pcg_hash(st.y ^ pcg_hash(frame ^ pcg_hash(seed ^ 0x6a09e667u))));
	uvec2 p = st * GRAD_STRATUM + uvec2(h % GRAD_STRATUM, (h / GRAD_STRATUM) % GRAD_STRATUM);
	return min(p, size - 1u);
}

// pix's place in its stratum, 0..8
uint grad_place(uvec2 pix)
{
	return pix.x % GRAD_STRATUM + GRAD_STRATUM * (pix.y % GRAD_STRATUM);
}

// A projected sample: the previous frame's stratum index + 1 above 4 bits
// of the pixel it lands on. atomicMax keeps one of those that meet in a
// stratum, the same whatever the order (a seed renders the same frames).
uint grad_key(uint prev_stratum, uvec2 pix)
{
	return ((prev_stratum + 1u) << 4) | grad_place(pix);
}

#endif
