/* pack.h: the G-buffer's encodings on the host: half floats, 16-bit snorm
 * and octahedral unit vectors, as shaders/gbuffer_pack.glsl and the
 * Vulkan format conversions make them on the GPU (dump, tests).
 * Does not: touch Vulkan or allocate.
 */
#ifndef FAUST_PACK_H
#define FAUST_PACK_H

#include <stdint.h>

/* IEEE 754 binary16 to float (exact), and float to binary16 rounding to
 * nearest even, overflow to infinity (Vulkan's conversion to SFLOAT16). */
float pack_half_to_float(uint16_t h);
uint16_t pack_float_to_half(float f);
/* Vulkan's SNORM16: round(clamp(x, -1, 1) * 32767), and back max(v / 32767, -1). */
int16_t pack_float_to_snorm16(float x);
float pack_snorm16_to_float(int16_t v);
/* Octahedral map of a unit vector to [-1, 1]^2 and back (normalised). */
void pack_oct_encode(const float n[3], float e[2]);
void pack_oct_decode(const float e[2], float n[3]);

#endif
