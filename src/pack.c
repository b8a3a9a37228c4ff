/* pack.c: the G-buffer's encodings on the host (see pack.h). */
#include "pack.h"

#include <math.h>

float
pack_half_to_float(uint16_t h)
{
	uint32_t e = (h >> 10) & 31u, m = h & 1023u;
	float v = e == 0 ? ldexpf((float)m, -24) : e == 31 ? (m ? NAN : INFINITY) : ldexpf((float)(m | 1024u), (int)e - 25);
	return (h & 0x8000u) ? -v : v;
}

uint16_t
pack_float_to_half(float f)
{
	union {
		float f;
		uint32_t u;
	} v = {.f = f}; /* C11 6.5.2.3: reading another member reinterprets the bytes */
	uint32_t x = v.u;
	uint16_t sign = (uint16_t)((x >> 16) & 0x8000u);
	uint32_t ax = x & 0x7fffffffu;
	if (ax >= 0x7f800000u) /* inf, nan */
		return (uint16_t)(sign | 0x7c00u | (ax > 0x7f800000u ? 0x200u : 0u));
	if (ax >= 0x477ff000u) /* rounds to 65536 or more */
		return (uint16_t)(sign | 0x7c00u);
	if (ax < 0x38800000u) { /* below 2^-14: subnormal half, steps of 2^-24 */
		float a = fabsf(f);
		return (uint16_t)(sign | (uint16_t)lrintf(a * 16777216.0f)); /* rint: nearest even */
	}
	/* normal: drop 13 mantissa bits, round to nearest even */
	uint32_t r = ax - 0x38000000u; /* rebias the exponent from 127 to 15 */
	uint32_t half = (r >> 13) + (((r & 0x1fffu) > 0x1000u || ((r & 0x1fffu) == 0x1000u && ((r >> 13) & 1u))) ? 1u : 0u);
	return (uint16_t)(sign | half);
}

int16_t
pack_float_to_snorm16(float x)
{
	float c = x != x ? 0.0f : fminf(fmaxf(x, -1.0f), 1.0f);
	return (int16_t)lrintf(c * 32767.0f);
}

float
pack_snorm16_to_float(int16_t v)
{
	return fmaxf((float)v / 32767.0f, -1.0f);
}

static float
sign_not_zero(float v)
{
	return v >= 0.0f ? 1.0f : -1.0f;
}

void
pack_oct_encode(const float n[3], float e[2])
{
	float l1 = fabsf(n[0]) + fabsf(n[1]) + fabsf(n[2]);
	float p[3] = {n[0] / l1, n[1] / l1, n[2] / l1};
	if (p[2] >= 0.0f) {
		e[0] = p[0];
		e[1] = p[1];
	} else {
		e[0] = (1.0f - fabsf(p[1])) * sign_not_zero(p[0]);
		e[1] = (1.0f - fabsf(p[0])) * sign_not_zero(p[1]);
	}
}

void
pack_oct_decode(const float e[2], float n[3])
{
	n[0] = e[0];
	n[1] = e[1];
	n[2] = 1.0f - fabsf(e[0]) - fabsf(e[1]);
	if (n[2] < 0.0f) {
		float x = n[0], y = n[1];
		n[0] = (1.0f - fabsf(y)) * sign_not_zero(x);
		n[1] = (1.0f - fabsf(x)) * sign_not_zero(y);
	}
	float l = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
	for (int k = 0; k < 3; k++)
		n[k] /= l;
}
