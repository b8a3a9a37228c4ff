#version 460
// svgf_temporal.comp: reprojection and temporal accumulation (Schied et al.
// 2017, section 4.1). Colour: EMA with alpha = max(alpha, 1/n). Luminance
// moments: the EMA form of Welford's algorithm (mean and variance about the
// running mean), so a bright, quiet signal keeps its variance in fp32.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "svgf_common.glsl"

layout(set = 0, binding = SV_B_RADIANCE, rgba32f) uniform readonly image2D radiance;
layout(set = 0, binding = SV_B_GB_DM, rgba32f) uniform readonly image2D gb_dm;
layout(set = 0, binding = SV_B_GB_NI, rgba32f) uniform readonly image2D gb_ni;
layout(set = 0, binding = SV_B_GB_DM_PREV, rgba32f) uniform readonly image2D gb_dm_prev;
layout(set = 0, binding = SV_B_GB_NI_PREV, rgba32f) uniform readonly image2D gb_ni_prev;
layout(set = 0, binding = SV_B_HIST_PREV, rgba32f) uniform readonly image2D hist_prev;
layout(set = 0, binding = SV_B_HIST_CUR, rgba32f) uniform writeonly image2D hist_cur;
layout(set = 0, binding = SV_B_MOM_PREV, rgba32f) uniform readonly image2D mom_prev;
layout(set = 0, binding = SV_B_MOM_CUR, rgba32f) uniform writeonly image2D mom_cur;
layout(set = 0, binding = SV_B_OUT, rgba32f) uniform writeonly image2D out_img;
layout(set = 0, binding = SV_B_GEO, rgba32f) uniform writeonly image2D geo;

vec3 load_radiance(ivec2 q)
{
	vec3 x = imageLoad(radiance, q).rgb;
	return finite3(x) ? x : vec3(0.0); // a NaN or Inf sample would stay in the history forever
}

// Is the previous frame's pixel t the same surface as this pixel?
bool consistent(ivec2 t, vec4 dm, vec4 ni)
{
	if (!inside(t))
		return false;
	vec4 pni = imageLoad(gb_ni_prev, t);
	if (pni.w != ni.w)
		return false; // another instance, or the background
	if (dot(pni.xyz, ni.xyz) < 0.9)
		return false; // ~25 degrees
	float pz = imageLoad(gb_dm_prev, t).x;
	return abs(pz - dm.x) <= 3.0 * dm.y + 0.01 * dm.x;
}

// Firefly clamp: a sample over SV_FIREFLY_K times the brightest of its 8
// neighbours is scaled down to that. Unclamped, one 1e6 sample inflates
// the 7x7 variance estimate of every neighbour and the a-trous steps then
// spread it over the whole image. No clamp when all neighbours are black
// (sparse 1-spp samples in dark regions: no scale to compare with).
vec3 firefly_clamp(ivec2 pix, vec3 x)
{
	float nmax = 0.0;
	for (int dy = -1; dy <= 1; dy++)
		for (int dx = -1; dx <= 1; dx++) {
			ivec2 q = pix + ivec2(dx, dy);
			if ((dx != 0 || dy != 0) && inside(q))
				nmax = max(nmax, luminance(load_radiance(q)));
		}
	float lx = luminance(x);
	if (nmax > 0.0 && lx > SV_FIREFLY_K * nmax)
		x *= SV_FIREFLY_K * nmax / lx;
	return x;
}

// Adds the previous frame's colour and moments at t, weighted w, where t is
// the same surface and its history is finite.
void gather(ivec2 t, float w, vec4 dm, vec4 ni, inout vec3 hc_sum, inout vec3 hm_sum, inout float wsum)
{
	if (!consistent(t, dm, ni))
		return;
	vec3 hc = imageLoad(hist_prev, t).rgb;
	vec3 hm = imageLoad(mom_prev, t).xyz;
	if (!finite3(hc) || !finite3(hm))
		return;
	hc_sum += w * hc;
	hm_sum += w * hm;
	wsum += w;
}

// The history at this pixel's previous position: bilinear over the consistent
// taps, else any consistent pixel of the 3x3 around it. Returns the weight sum
// (0: no history) with the weighted sums of colour and moments.
float reproject(ivec2 pix, vec4 dm, vec4 ni, out vec3 hc_sum, out vec3 hm_sum)
{
	hc_sum = vec3(0.0);
	hm_sum = vec3(0.0); // mean, variance, history length
	float wsum = 0.0;
	vec2 prev = vec2(pix) + 0.5 + dm.zw - 0.5; // previous position, in texel-centre units
	ivec2 b = ivec2(floor(prev));
	vec2 f = prev - vec2(b);
	for (int i = 0; i < 4; i++) {
		ivec2 o = ivec2(i & 1, i >> 1);
		float w = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
		if (!(w <= 0.0))
			gather(b + o, w, dm, ni, hc_sum, hm_sum, wsum);
	}
	if (wsum >= 0.01)
		return wsum;
	// bilinear footprint failed
	hc_sum = vec3(0.0);
	hm_sum = vec3(0.0);
	wsum = 0.0;
	ivec2 c = ivec2(floor(prev + 0.5));
	for (int dy = -1; dy <= 1; dy++)
		for (int dx = -1; dx <= 1; dx++)
			gather(c + ivec2(dx, dy), 1.0, dm, ni, hc_sum, hm_sum, wsum);
	return wsum;
}

void main()
{
	ivec2 pix = ivec2(gl_GlobalInvocationID.xy);
	if (!inside(pix))
		return;
	vec3 x = firefly_clamp(pix, load_radiance(pix));
	vec4 dm = imageLoad(gb_dm, pix);
	vec4 ni = imageLoad(gb_ni, pix);
	float lum = luminance(x);

	vec3 hc = vec3(0.0);
	vec3 hm = vec3(0.0);
	float wsum = 0.0;
	if ((pc.q.x & SV_FLAG_HISTORY) != 0u && ni.w > 0.0 && finite4(dm))
		wsum = reproject(pix, dm, ni, hc, hm);
	vec3 c;
	vec3 m;
	if (wsum > 0.0) {
		hc /= wsum;
		hm /= wsum;
		float n = min(hm.z + 1.0, SV_MAX_HISTORY);
		float ac = max(pc.p.x, 1.0 / n);
		float am = max(pc.p.y, 1.0 / n);
		// (1 - a) h + a x, not h + a (x - h): alpha = 1 gives exactly x
		c = (1.0 - ac) * hc + ac * x;
		float d = lum - hm.x;
		// EMA Welford: var' = (1 - a) (var + a d^2); a = 1/n gives the population variance
		m = vec3((1.0 - am) * hm.x + am * lum, (1.0 - am) * (max(hm.y, 0.0) + am * d * d), n);
	} else {
		c = x; // disocclusion, first frame or background: history restarts
		m = vec3(lum, 0.0, 1.0);
	}
	imageStore(out_img, pix, vec4(c, m.y));
	if ((pc.q.x & SV_FLAG_NO_GEO) == 0u)
		imageStore(geo, pix, ni.w != 0.0 ? vec4(ni.xyz, dm.x) : vec4(0.0));
	imageStore(mom_cur, pix, vec4(m, 0.0));
	if ((pc.q.x & SV_FLAG_WRITE_HIST) != 0u)
		imageStore(hist_cur, pix, vec4(c, 0.0));
}
