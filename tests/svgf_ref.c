/* svgf_ref.c: CPU reference of the SVGF temporal and a-trous passes (see svgf_ref.h). */
#include "svgf_ref.h"

#include "shared.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct img {
	uint32_t w, h;
};

static float
lumf(const float *c)
{
	return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2];
}

static bool
finite_n(const float *v, int n)
{
	for (int i = 0; i < n; i++)
		if (!isfinite(v[i]))
			return false;
	return true;
}

static bool
inside(struct img im, int x, int y)
{
	return x >= 0 && y >= 0 && x < (int)im.w && y < (int)im.h;
}

static const float *
at(const float *p, struct img im, int x, int y)
{
	return p + ((size_t)y * im.w + (size_t)x) * 4;
}

static float
depth_sigma(float z, float grad, float dist)
{
	return (float)SV_SIGMA_Z * grad * dist + 1e-3f * fabsf(z) + 1e-20f;
}

static void
load_radiance(const float *rad, struct img im, int x, int y, float o[3])
{
	const float *p = at(rad, im, x, y);
	bool ok = finite_n(p, 3);
	for (int k = 0; k < 3; k++)
		o[k] = ok ? p[k] : 0.0f;
}

static bool
consistent(struct img im, int x, int y, const float *dm, const float *ni, struct svgf_ref_gbuf prev)
{
	if (!inside(im, x, y))
		return false;
	const float *pni = at(prev.ni, im, x, y);
	if (pni[3] != ni[3])
		return false;
	if (pni[0] * ni[0] + pni[1] * ni[1] + pni[2] * ni[2] < 0.9f)
		return false;
	float pz = at(prev.dm, im, x, y)[0];
	return fabsf(pz - dm[0]) <= 3.0f * dm[1] + 0.01f * dm[0];
}

void
svgf_ref_temporal(uint32_t w, uint32_t h, const float *radiance, struct svgf_ref_gbuf cur,
		  struct svgf_ref_gbuf prev, const float *hist_prev, const float *mom_prev, bool history,
		  float color_alpha, float moments_alpha, float *out, float *mom)
{
	struct img im = {w, h};
	for (int y = 0; y < (int)h; y++)
		for (int x = 0; x < (int)w; x++) {
			float xc[3];
			load_radiance(radiance, im, x, y, xc);
			float nmax = 0.0f;
			for (int dy = -1; dy <= 1; dy++)
				for (int dx = -1; dx <= 1; dx++)
					if ((dx != 0 || dy != 0) && inside(im, x + dx, y + dy)) {
						float q[3];
						load_radiance(radiance, im, x + dx, y + dy, q);
						nmax = fmaxf(nmax, lumf(q));
					}
			float lx = lumf(xc);
			if (nmax > 0.0f && lx > (float)SV_FIREFLY_K * nmax)
				for (int k = 0; k < 3; k++)
					xc[k] *= (float)SV_FIREFLY_K * nmax / lx;
			const float *dm = at(cur.dm, im, x, y), *ni = at(cur.ni, im, x, y);
			float lum = lumf(xc);
			float pc[3] = {0, 0, 0}, pm[3] = {0, 0, 0}, wsum = 0.0f;
			if (history && ni[3] > 0.0f && finite_n(dm, 4)) {
				float px = (float)x + dm[2], py = (float)y + dm[3];
				int bx = (int)floorf(px), by = (int)floorf(py);
				float fx = px - (float)bx, fy = py - (float)by;
				for (int i = 0; i < 4; i++) {
					int ox = i & 1, oy = i >> 1;
					float wt = (ox ? fx : 1.0f - fx) * (oy ? fy : 1.0f - fy);
					if (wt <= 0.0f || !consistent(im, bx + ox, by + oy, dm, ni, prev))
						continue;
					const float *hc = at(hist_prev, im, bx + ox, by + oy);
					const float *hm = at(mom_prev, im, bx + ox, by + oy);
					if (!finite_n(hc, 3) || !finite_n(hm, 3))
						continue;
					for (int k = 0; k < 3; k++) {
						pc[k] += wt * hc[k];
						pm[k] += wt * hm[k];
					}
					wsum += wt;
				}
				if (wsum < 0.01f) {
					memset(pc, 0, sizeof(pc));
					memset(pm, 0, sizeof(pm));
					wsum = 0.0f;
					int cx = (int)floorf(px + 0.5f), cy = (int)floorf(py + 0.5f);
					for (int dy = -1; dy <= 1; dy++)
						for (int dx = -1; dx <= 1; dx++) {
							int tx = cx + dx, ty = cy + dy;
							if (!consistent(im, tx, ty, dm, ni, prev))
								continue;
							const float *hc = at(hist_prev, im, tx, ty);
							const float *hm = at(mom_prev, im, tx, ty);
							if (!finite_n(hc, 3) || !finite_n(hm, 3))
								continue;
							for (int k = 0; k < 3; k++) {
								pc[k] += hc[k];
								pm[k] += hm[k];
							}
							wsum += 1.0f;
						}
				}
			}
			float c[3], m[3];
			if (wsum > 0.0f) {
				for (int k = 0; k < 3; k++) {
					pc[k] /= wsum;
					pm[k] /= wsum;
				}
				float n = fminf(pm[2] + 1.0f, (float)SV_MAX_HISTORY);
				float ac = fmaxf(color_alpha, 1.0f / n), am = fmaxf(moments_alpha, 1.0f / n);
				for (int k = 0; k < 3; k++)
					c[k] = (1.0f - ac) * pc[k] + ac * xc[k];
				float d = lum - pm[0];
				m[0] = (1.0f - am) * pm[0] + am * lum;
				m[1] = (1.0f - am) * (fmaxf(pm[1], 0.0f) + am * d * d);
				m[2] = n;
			} else {
				memcpy(c, xc, sizeof(c));
				m[0] = lum;
				m[1] = 0.0f;
				m[2] = 1.0f;
			}
			float *o = out + ((size_t)y * w + (size_t)x) * 4, *mo = mom + ((size_t)y * w + (size_t)x) * 4;
			o[0] = c[0];
			o[1] = c[1];
			o[2] = c[2];
			o[3] = m[1];
			mo[0] = m[0];
			mo[1] = m[1];
			mo[2] = m[2];
			mo[3] = 0.0f;
		}
}

static void
load_in(const float *in, struct img im, int x, int y, float o[4])
{
	const float *p = at(in, im, x, y);
	bool ok = finite_n(p, 4);
	for (int k = 0; k < 4; k++)
		o[k] = ok ? p[k] : 0.0f;
	o[3] = fmaxf(o[3], 0.0f);
}

/* mirrors shaders/svgf_atrous.glsl for kernel k (svgf_kernels[]) */
void
svgf_ref_atrous(uint32_t w, uint32_t h, const float *in, struct svgf_ref_gbuf cur, int step,
		const struct svgf_kernel_desc *k, float *out)
{
	struct img im = {w, h};
	static const float h5[3] = {0.375f, 0.25f, 0.0625f}, h3[2] = {0.5f, 0.25f};
	const float *hk = k->radius == 2 ? h5 : h3;
	const int R = (int)k->radius;
	for (int y = 0; y < (int)h; y++)
		for (int x = 0; x < (int)w; x++) {
			float c[4], o[4];
			load_in(in, im, x, y, c);
			memcpy(o, c, sizeof(o));
			const float *ni = at(cur.ni, im, x, y), *dm = at(cur.dm, im, x, y);
			if (ni[3] != 0.0f) {
				float vf = 0, vw = 0;
				/* the 3x3 prefilter; a var_once kernel only at step 1 */
				int pr = k->var_once && step > 1 ? 0 : 1;
				for (int dy = -pr; dy <= pr; dy++)
					for (int dx = -pr; dx <= pr; dx++) {
						if (!inside(im, x + dx, y + dy))
							continue;
						float q[4];
						load_in(in, im, x + dx, y + dy, q);
						float kw = (dx == 0 ? 0.5f : 0.25f) * (dy == 0 ? 0.5f : 0.25f);
						vf += kw * q[3];
						vw += kw;
					}
				vf = fmaxf(vf / vw, 0.0f);
				float lc = lumf(c);
				float sc[3] = {0, 0, 0}, sv = 0, sw = 0;
				for (int yy = -R; yy <= R; yy++)
					for (int xx = -R; xx <= R; xx++) {
						int qx = x + xx * step, qy = y + yy * step;
						if (!inside(im, qx, qy))
							continue;
						float cq[4];
						load_in(in, im, qx, qy, cq);
						float wt = hk[abs(xx)] * hk[abs(yy)];
						if (xx != 0 || yy != 0) {
							const float *nq = at(cur.ni, im, qx, qy);
							float zq = at(cur.dm, im, qx, qy)[0];
							float dist = (float)step * sqrtf((float)(xx * xx + yy * yy));
							float wz = fabsf(dm[0] - zq) / depth_sigma(dm[0], dm[1], dist);
							/* the luminance scale from the mean of both ends' variances */
							float phi_l = (float)SV_SIGMA_L * sqrtf(0.5f * (vf + cq[3]) + 5e-21f);
							float wl = fabsf(lc - lumf(cq)) / phi_l;
							float dn = fmaxf(ni[0] * nq[0] + ni[1] * nq[1] + ni[2] * nq[2], 0.0f);
							float wn = dn; /* dn^128: seven squarings, as the shader */
							for (int i = 0; i < 7; i++)
								wn *= wn;
							wt = wt * wn * expf(-wz - wl);
						}
						for (int j = 0; j < 3; j++)
							sc[j] += wt * cq[j];
						sv += wt * wt * cq[3];
						sw += wt;
					}
				for (int j = 0; j < 3; j++)
					o[j] = sc[j] / sw;
				o[3] = sv / (sw * sw);
				if (!finite_n(o, 4))
					memcpy(o, c, sizeof(o));
			}
			memcpy(out + ((size_t)y * w + (size_t)x) * 4, o, sizeof(o));
		}
}
