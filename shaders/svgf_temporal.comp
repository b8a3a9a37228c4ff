#version 460
// svgf_temporal.comp: reprojection and temporal accumulation (Schied et al.
// 2017, section 4.1). Colour: EMA with alpha = max(alpha, 1/n). Luminance
// moments: the EMA form of Welford's algorithm (mean and variance about the
// running mean), so a bright, quiet signal keeps its variance in fp32.
// Two dispatches (svgf.c): with SV_FLAG_FIREFLY the clamp's scale goes into
// the radiance's alpha (the neighbours read only its rgb); then the pass
// proper reads its own pixel of the radiance alone, so it writes its output
// over it (SV_B_OUT is the radiance image: 16 B/px less at this step).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_image_load_formatted : require // the id image: r16ui or r32ui
#include "shared.h"
#include "svgf_common.glsl"
#include "camera.glsl"
#include "gbuffer_pack.glsl"
#include "svgf_moments.glsl"

layout(set = 0, binding = SV_B_RADIANCE, rgba32f) uniform readonly image2D radiance;
layout(set = 0, binding = SV_B_GB_DEPTH, r32f) uniform readonly image2D gb_depth;
layout(set = 0, binding = SV_B_GB_NORMAL, rg16_snorm) uniform readonly image2D gb_normal;
layout(set = 0, binding = SV_B_GB_ID) uniform readonly uimage2D gb_id;
layout(set = 0, binding = SV_B_GB_GM, r16f) uniform readonly image2D gb_gm; // the depth's gradient
layout(set = 0, binding = SV_B_GB_DEPTH_PREV, r32f) uniform readonly image2D gb_depth_prev;
layout(set = 0, binding = SV_B_GB_NORMAL_PREV, rg16_snorm) uniform readonly image2D gb_normal_prev;
layout(set = 0, binding = SV_B_GB_ID_PREV) uniform readonly uimage2D gb_id_prev;
layout(set = 0, binding = SV_B_HIST_PREV, rgba32f) uniform readonly image2D hist_prev;
layout(set = 0, binding = SV_B_MOM_PREV) uniform readonly image2D mom_prev; // rg32f or r32f: svgf_moments.glsl
layout(set = 0, binding = SV_B_MOM_CUR) uniform writeonly image2D mom_cur;
layout(set = 0, binding = SV_B_OUT, rgba32f) uniform writeonly image2D out_img; // the radiance image
layout(set = 0, binding = SV_B_GRAD_ALPHA, r16f) uniform readonly image2D grad_alpha;
layout(set = 0, binding = SV_B_INSTANCES, std430) readonly buffer Instances { InstanceData instances[]; };
// readback (SV_FLAG_WRITE_MOTION): the motion as derived here, for dump
layout(set = 0, binding = SV_B_MOTION, rg32f) uniform writeonly image2D motion_out;
#include "gbuffer_motion.glsl"

vec3 finite_or_0(vec3 x)
{
	return finite3(x) ? x : vec3(0.0); // a NaN or Inf sample would stay in the history forever
}

vec3 load_radiance(ivec2 q)
{
	return finite_or_0(imageLoad(radiance, q).rgb);
}

// The previous frame's colour and its mean, variance and history length
// at t (the length rides in the colour history's alpha)
void load_history(ivec2 t, out vec3 hc, out vec3 hm)
{
	vec4 h = imageLoad(hist_prev, t);
	hc = h.rgb;
	hm = vec3(moments_unpack(imageLoad(mom_prev, t), hc), h.a);
}

// Is the previous frame's pixel t the same surface as this pixel (depth z,
// its gradient grad, normal n, instance id)?
bool consistent(ivec2 t, float z, float grad, vec3 n, uint id)
{
	if (!inside(t))
		return false;
	if (imageLoad(gb_id_prev, t).x != id)
		return false; // another instance, or the background
	if (dot(oct_decode(imageLoad(gb_normal_prev, t).xy), n) < 0.9)
		return false; // ~25 degrees
	float pz = imageLoad(gb_depth_prev, t).x;
	return abs(pz - z) <= 3.0 * grad + 0.01 * z;
}

void main()
{
	ivec2 pix = ivec2(gl_GlobalInvocationID.xy);
	if (!inside(pix))
		return;
	if ((pc.q.x & SV_FLAG_FIREFLY) != 0u) {
		// Firefly clamp: a sample over K (--firefly-clamp) times the brightest of its 8
		// neighbours is scaled down to that. Unclamped, one 1e6 sample inflates
		// the 7x7 variance estimate of every neighbour and the a-trous steps then
		// spread it over the whole image. No clamp when all neighbours are black
		// (sparse 1-spp samples in dark regions: no scale to compare with).
		vec4 r = imageLoad(radiance, pix);
		float nmax = 0.0;
		for (int dy = -1; dy <= 1; dy++)
			for (int dx = -1; dx <= 1; dx++) {
				ivec2 q = pix + ivec2(dx, dy);
				if ((dx != 0 || dy != 0) && inside(q))
					nmax = max(nmax, luminance(load_radiance(q)));
			}
		float lx = luminance(finite_or_0(r.rgb));
		float fk = uintBitsToFloat(pc.q.w);
		float scale = nmax > 0.0 && lx > fk * nmax ? fk * nmax / lx : 1.0;
		// stored only where the alpha is not the scale already (the tracer
		// writes 1: a pixel that is no firefly costs no store, which is
		// most of this dispatch's time on lavapipe); the rgb stored back is
		// the one read, bit for bit: what a neighbour reads either way
		if (r.a != scale)
			imageStore(out_img, pix, vec4(r.rgb, scale));
		return;
	}
	vec4 r = imageLoad(radiance, pix);
	vec3 x = finite_or_0(r.rgb) * r.a; // the clamp's scale, 1 when it did not clamp
	float z = imageLoad(gb_depth, pix).x;
	uint id = imageLoad(gb_id, pix).x;
	vec4 gm = vec4(imageLoad(gb_gm, pix).x, gb_motion(pix, z, id), 0.0); // x depth gradient, yz motion
	if ((pc.q.x & SV_FLAG_WRITE_MOTION) != 0u)
		imageStore(motion_out, pix, vec4(gm.yz, 0.0, 0.0));
	vec3 n = oct_decode(imageLoad(gb_normal, pix).xy);
	float lum = luminance(x);

	vec3 pc_ = vec3(0.0);
	vec3 pm = vec3(0.0); // mean, variance, history length
	float wsum = 0.0;
	if ((pc.q.x & SV_FLAG_HISTORY) != 0u && id != 0u && finite4(gm) && !isnan(z) && !isinf(z)) {
		// previous position, in texel-centre units: the pixel's own moved by
		// the unjittered motion (the history is the pixel's, whatever the
		// frame's jitter: README, Antialiasing)
		vec2 prev = vec2(pix) + 0.5 + gm.yz - 0.5;
		ivec2 b = ivec2(floor(prev));
		vec2 f = prev - vec2(b);
		for (int i = 0; i < 4; i++) {
			ivec2 o = ivec2(i & 1, i >> 1);
			float w = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
			if (w <= 0.0 || !consistent(b + o, z, gm.x, n, id))
				continue;
			vec3 hc, hm;
			load_history(b + o, hc, hm);
			if (!finite3(hc) || !finite3(hm))
				continue;
			pc_ += w * hc;
			pm += w * hm;
			wsum += w;
		}
		if (wsum < 0.01) {
			// bilinear footprint failed: any consistent pixel of the 3x3 around it
			pc_ = vec3(0.0);
			pm = vec3(0.0);
			wsum = 0.0;
			ivec2 c = ivec2(floor(prev + 0.5));
			for (int dy = -1; dy <= 1; dy++)
				for (int dx = -1; dx <= 1; dx++) {
					ivec2 t = c + ivec2(dx, dy);
					if (!consistent(t, z, gm.x, n, id))
						continue;
					vec3 hc, hm;
					load_history(t, hc, hm);
					if (!finite3(hc) || !finite3(hm))
						continue;
					pc_ += hc;
					pm += hm;
					wsum += 1.0;
				}
		}
	}
	vec3 c;
	vec3 m;
	if (wsum > 0.0) {
		pc_ /= wsum;
		pm /= wsum;
		float hist = pm.z, lambda = 0.0;
		if ((pc.q.x & SV_FLAG_GRADIENTS) != 0u) {
			// >>temporal gradients (A-SVGF): where the shading changed by a
			// fraction lambda, the history counts for n (1 - lambda)^10
			// frames; lambda 1 restarts it (and its moments) from this frame
			lambda = clamp(imageLoad(grad_alpha, pix / int(GRAD_STRATUM)).x, 0.0, 1.0);
			hist *= pow(1.0 - lambda, GRAD_HISTORY_POW);
		}
		float n = min(hist + 1.0, SV_MAX_HISTORY);
		// >>temporal gradients: and the new frame's weight goes lambda of the way to 1 (Q2RTX)
		float ac = mix(max(pc.p.x, 1.0 / n), 1.0, lambda);
		float am = mix(max(pc.p.y, 1.0 / n), 1.0, lambda);
		// (1 - a) h + a x, not h + a (x - h): alpha = 1 gives exactly x
		c = (1.0 - ac) * pc_ + ac * x;
		float d = lum - pm.x;
		// EMA Welford: var' = (1 - a) (var + a d^2); a = 1/n gives the population variance
		m = vec3((1.0 - am) * pm.x + am * lum, (1.0 - am) * (max(pm.y, 0.0) + am * d * d), n);
	} else {
		c = x; // disocclusion, first frame or background: history restarts
		m = vec3(lum, 0.0, 1.0);
	}
	// a: the history length, for the variance pass and the colour history
	// (the variance is in the moments)
	imageStore(out_img, pix, vec4(c, m.z));
	imageStore(mom_cur, pix, moments_pack(m.xy));
}
