/* test_pack: the G-buffer's encodings (src/pack.c, the same as
 * shaders/gbuffer_pack.glsl and Vulkan's format conversions) round-trip
 * within their error bounds over the ranges that occur. */
#include "pack.h"
#include "shared.h"
#include "support.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* angle between unit vectors, robust near 0 (atan2 of |a x b| and a.b) */
static double
angle(const float a[3], const double b[3])
{
	double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
	double s = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
	return atan2(s, a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

/* through two 16-bit snorm channels, as the G-buffer stores it */
static void
oct_round_trip(const double n[3], float out[3])
{
	float f[3] = {(float)n[0], (float)n[1], (float)n[2]}, e[2];
	pack_oct_encode(f, e);
	float q[2] = {pack_snorm16_to_float(pack_float_to_snorm16(e[0])),
		      pack_snorm16_to_float(pack_float_to_snorm16(e[1]))};
	pack_oct_decode(q, out);
}

/* Octahedral normals: 400k directions on a Fibonacci sphere plus the axes
 * and the fold's edges. Bound: rounding moves each of e's coordinates by
 * at most q/2 (q = 1/32767), so the point p = (x, y, 1 - |x| - |y|) by at
 * most sqrt(6) q/2; normalising divides by |p| >= 1/sqrt(3) (a face's
 * centre): 3 sqrt(2)/2 q = 6.47e-5 rad (Cigolle et al. 2014 reach 0.0025
 * degrees only by searching the rounding, which we do not). */
TEST(octahedral_normals)
{
	double worst = 0, len_err = 0;
	const uint32_t n = 400000;
	for (uint32_t i = 0; i < n + 26; i++) {
		double v[3];
		if (i < n) {
			double z = 1.0 - (2.0 * i + 1.0) / n, r = sqrt(1.0 - z * z), phi = i * 2.399963229728653;
			v[0] = r * cos(phi);
			v[1] = r * sin(phi);
			v[2] = z;
		} else { /* the 26 directions of a cube's faces, edges and corners */
			uint32_t k = i - n + (i - n >= 13 ? 1 : 0); /* skip (0,0,0) */
			v[0] = (double)(k % 3) - 1;
			v[1] = (double)(k / 3 % 3) - 1;
			v[2] = (double)(k / 9) - 1;
			double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
			for (int c = 0; c < 3; c++)
				v[c] /= l;
		}
		float o[3];
		oct_round_trip(v, o);
		worst = fmax(worst, angle(o, v));
		len_err = fmax(len_err, fabs(sqrt((double)o[0] * o[0] + (double)o[1] * o[1] + (double)o[2] * o[2]) - 1.0));
	}
	printf("    octahedral 2 x 16 bits: worst angle %.3g rad (%.5f deg), |n| within %.2g of 1\n", worst,
	       worst * 180.0 / M_PI, len_err);
	CHECK(worst <= 1.5 * sqrt(2.0) / 32767.0, "octahedral normal off by %.3g rad", worst);
	CHECK(len_err < 3e-7, "decoded normal length off by %.3g", len_err);
	/* what the temporal pass compares (dot >= 0.9) and the a-trous weighs
	 * (dot^128): 128 x the angle error squared / 2 at the worst */
	CHECK(128.0 * worst * worst / 2 < 1e-6, "normal weight changes by %.3g", 128.0 * worst * worst / 2);
}

/* half floats: exact for every half (all 65536 bit patterns), round to
 * nearest even with relative error <= 2^-11 over the normal range, and
 * absolute <= 2^-25 below it; the G-buffer's gradient (1e-8..1e3 units per
 * pixel) and motion (+-2048 px) lie in these ranges; overflow saturates to
 * infinity, which gm_pack clamps away first. */
TEST(half_floats)
{
	uint32_t wrong = 0;
	for (uint32_t h = 0; h < 65536; h++) {
		float f = pack_half_to_float((uint16_t)h);
		if (f != f)
			continue; /* NaN patterns need not survive */
		wrong += pack_float_to_half(f) != (uint16_t)h;
	}
	CHECK(wrong == 0, "%u halves do not survive float and back", wrong);
	double worst_rel = 0, worst_abs = 0;
	uint64_t s = 99;
	for (uint32_t i = 0; i < 2000000; i++) {
		s = s * 6364136223846793005ull + 1442695040888963407ull;
		double u = (double)(s >> 11) / 9007199254740992.0;
		/* log-uniform magnitude over 1e-9 .. 65000, both signs */
		double x = exp(log(1e-9) + u * (log(65000.0) - log(1e-9))) * ((s >> 3) & 1 ? -1 : 1);
		float back = pack_half_to_float(pack_float_to_half((float)x));
		double e = fabs(back - (double)(float)x);
		if (fabs(x) >= 6.103515625e-05)
			worst_rel = fmax(worst_rel, e / fabs((double)(float)x));
		else
			worst_abs = fmax(worst_abs, e);
	}
	printf("    half: worst relative %.3g (normal range), absolute %.3g (subnormal)\n", worst_rel, worst_abs);
	CHECK(worst_rel <= 1.0 / 2048.0, "relative error %.3g over 2^-11", worst_rel);
	CHECK(worst_abs <= 1.0 / 33554432.0, "absolute error %.3g over 2^-25", worst_abs);
	CHECK(pack_float_to_half(65504.0f) == 0x7bff && pack_float_to_half(65520.0f) == 0x7c00 &&
		      pack_float_to_half(-1e9f) == 0xfc00,
	      "65504 is the largest half, 65520 rounds to infinity");
	/* ties to even: 1 + 2^-11 lies halfway between 1 and 1 + 2^-10 */
	CHECK(pack_float_to_half(1.0f + 1.0f / 2048.0f) == 0x3c00 && pack_float_to_half(1.0f + 3.0f / 2048.0f) == 0x3c02,
	      "ties to even");
	/* motion: 1/500 px at 4 px (the reprojection's bilinear weights) */
	double m = 4.1234567;
	CHECK(fabs(pack_half_to_float(pack_float_to_half((float)m)) - m) < 1.0 / 500.0, "motion at 4 px");
}

TEST(snorm16)
{
	double worst = 0;
	for (int i = -40000; i <= 40000; i++) {
		float x = (float)i / 40000.0f;
		worst = fmax(worst, fabs(pack_snorm16_to_float(pack_float_to_snorm16(x)) - x));
	}
	CHECK(worst <= 0.5 / 32767.0 + 6e-8, "snorm16 round trip off by %.3g (float rounding: 6e-8)", worst);
	CHECK(pack_float_to_snorm16(2.0f) == 32767 && pack_float_to_snorm16(-2.0f) == -32767 &&
		      pack_snorm16_to_float(-32768) == -1.0f,
	      "snorm16 clamps (Vulkan: -32768 reads as -1)");
}

int
main(void)
{
	RUN(octahedral_normals);
	RUN(half_floats);
	RUN(snorm16);
	return test_summary("test_pack");
}
