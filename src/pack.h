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
/* Vulkan's unsigned 11- and 10-bit floats (5-bit exponent, 6 or 5 bits of
 * mantissa, no sign) to float (exact), and B10G11R11_UFLOAT_PACK32's three. */
float pack_ufloat_to_float(uint32_t bits, uint32_t mantissa_bits);
void pack_b10g11r11_to_float(uint32_t v, float rgb[3]);
/* Octahedral map of a unit vector to [-1, 1]^2 and back (normalised). */
void pack_oct_encode(const float n[3], float e[2]);
void pack_oct_decode(const float e[2], float n[3]);

#endif
