#version 460
// taa.comp: temporal antialiasing after remodulation (the SVGF paper's last
// pass; Karis 2014, variance clipping of Salvi 2016). The frames are
// jittered (camera.glsl), so blending them integrates the pixel filter. The
// history is reprojected with the G-buffer's motion (gbuffer_motion.glsl,
// from its depth and id), which carries no
// jitter: the history is the pixel's filtered value, centred on the pixel, so
// a static pixel reads its own history exactly (adding this frame's jitter
// minus the last one's would resample a still image by a new sub-pixel
// offset every frame and blur it). Ghosts: the history is clipped, in YCoCg,
// to the box mean +- gamma sigma of this frame's 3x3 neighbourhood
// (within its min/max), so what the current frame cannot show leaves it.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_image_load_formatted : require
#include "shared.h"

layout(local_size_x = PT_WORKGROUP_X, local_size_y = PT_WORKGROUP_Y) in;
layout(set = 0, binding = TAA_B_FRAME, std140) uniform Frame { FrameUniforms u; };
layout(set = 0, binding = TAA_B_IN, rgba32f) uniform readonly image2D in_img;
layout(set = 0, binding = TAA_B_GB_DEPTH, r32f) uniform readonly image2D gb_depth;
layout(set = 0, binding = TAA_B_GB_ID) uniform readonly uimage2D gb_id; // r16ui or r32ui
layout(set = 0, binding = TAA_B_INSTANCES, std430) readonly buffer Instances { InstanceData instances[]; };
layout(set = 0, binding = TAA_B_HIST_PREV, rgba16f) uniform readonly image2D hist_prev;
layout(set = 0, binding = TAA_B_HIST_CUR, rgba16f) uniform writeonly image2D hist_cur;
// rgba32f, a: the clip's move, relative; unformatted: without TAA_FLAG_OUT
// the history's rgba16f image is bound here, unwritten (resolve reads that)
layout(set = 0, binding = TAA_B_OUT) uniform writeonly image2D out_img;
layout(push_constant) uniform Push { TaaPush pc; }; // shared.h
#include "camera.glsl"
#include "gbuffer_pack.glsl"
#include "gbuffer_motion.glsl"

vec3 to_ycocg(vec3 c)
{
	return vec3(0.25 * c.r + 0.5 * c.g + 0.25 * c.b, 0.5 * c.r - 0.5 * c.b, -0.25 * c.r + 0.5 * c.g - 0.25 * c.b);
}

vec3 from_ycocg(vec3 c)
{
	return vec3(c.x + c.y - c.z, c.x + c.z, c.x - c.y - c.z);
}

bool inside(ivec2 q)
{
	return all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, ivec2(u.size.xy)));
}

vec3 load_current(ivec2 q)
{
	vec3 c = imageLoad(in_img, clamp(q, ivec2(0), ivec2(u.size.xy) - 1)).rgb;
	return any(isnan(c)) || any(isinf(c)) ? vec3(0.0) : c;
}

// h moved along the line to the box's centre until it lies inside the box
vec3 clip_box(vec3 lo, vec3 hi, vec3 h)
{
	vec3 c = 0.5 * (lo + hi), e = 0.5 * (hi - lo) + 1e-7;
	vec3 v = h - c;
	vec3 a = abs(v) / e;
	float m = max(a.x, max(a.y, a.z));
	return m > 1.0 ? c + v / m : h;
}

// Whether a pixel of id has motion 0 for certain: the sky, or under a
// still camera (this frame's flags) an instance that is still this frame or
// never animated (taa.c's mask), so that the common pixel of a moving
// scene derives none (gb_motion's reconstruction is most of this pass).
bool taa_still(uint id)
{
	if (id == 0u)
		return true;
	uint i = min(gb_id_instance(id), 63u);
	bool animated = ((i < 32u ? pc.flags.z : pc.flags.w) >> (i & 31u) & 1u) != 0u;
	return (u.size.z & FRAME_FLAG_STILL_CAMERA) != 0u && ((u.size.z & FRAME_FLAG_STILL_INSTANCES) != 0u || !animated);
}

// The motion the history is fetched by: the pixel's own, or where a
// neighbour (of 4) of another instance moves away from it, the longest such.
// A pixel on a moving edge holds a mix of both sides; where its jittered
// sample hit the still side (motion 0) it would keep last frame's mix, and
// the edge behind a mover trails it (its pixels stay too bright for the
// history's ~10 frames). Not ahead of the mover: fetched by its motion, a
// pixel there takes the fraction it moved of the partly covered pixel
// behind it, every frame, though the edge has not reached it (a box-filtered
// edge is no ramp between pixel centres): the showcase's light leaked into
// the row ahead of it (at 160x90 0.0253 RMSE against 0.0243; behind only,
// 0.0235). Karis 2014 takes the nearest depth's motion: wrong where the
// mover lies on a surface (the light, 0.01 below a ceiling whose depth
// changes 0.2 a pixel row).
vec2 taa_motion(ivec2 pix)
{
	const uint still = FRAME_FLAG_STILL_CAMERA | FRAME_FLAG_STILL_INSTANCES;
	if ((u.size.z & still) == still)
		return vec2(0.0); // nothing moves this frame
	uint id = imageLoad(gb_id, pix).x;
	vec2 mv = taa_still(id) ? vec2(0.0) : gb_motion(pix, imageLoad(gb_depth, pix).x, id);
	for (int i = 0; i < 4; i++) {
		ivec2 q = clamp(pix + ivec2(i == 0 ? -1 : i == 1 ? 1 : 0, i == 2 ? -1 : i == 3 ? 1 : 0), ivec2(0),
				ivec2(u.size.xy) - 1);
		uint iq = imageLoad(gb_id, q).x;
		if ((iq >> 1) == (id >> 1) || taa_still(iq)) // the same rigid motion, or none
			continue;
		vec2 mq = gb_motion(q, imageLoad(gb_depth, q).x, iq);
		// behind the mover only: the fetch moves away from q
		if (dot(mq, vec2(q - pix)) < 0.0 && dot(mq, mq) > dot(mv, mv))
			mv = mq;
	}
	return mv;
}

// Catmull-Rom's weights of the texels at -1, 0, 1, 2 for a point t of
// [0, 1) past 0 (Keys' cubic, a = -0.5: it reproduces quadratics)
vec4 catmull_rom(float t)
{
	return vec4(t * (-0.5 + t * (1.0 - 0.5 * t)), 1.0 + t * t * (-2.5 + 1.5 * t), t * (0.5 + t * (2.0 - 1.5 * t)),
		    t * t * (-0.5 + 0.5 * t));
}

// The history at p (pixel coordinates, centres at integers), over the
// texels inside the image (wsum: their weight). Catmull-Rom, 4x4 less the
// corners (Jimenez 2016's footprint): a bilinear fetch at a fraction f of a
// texel blurs by a variance f (1 - f), and a pixel that moves every frame is
// fetched again every frame, so its blur adds up until the 3x3 clip stops
// it; Catmull-Rom's variance is 0 (test_aa's slow edge, 0.1 px a frame:
// +0.069 px^2 bilinear, +0.03 this, the still edge's residual 0.024). Its
// ringing is clipped with the rest (main). A still pixel (f = 0) loads its
// one texel.
vec4 load_history(vec2 p, out float wsum)
{
	ivec2 b = ivec2(floor(p));
	vec2 f = p - vec2(b);
	if (f == vec2(0.0)) { // the common still pixel
		wsum = inside(b) ? 1.0 : 0.0;
		return inside(b) ? imageLoad(hist_prev, b) : vec4(0.0);
	}
	vec4 wx = catmull_rom(f.x), wy = catmull_rom(f.y);
	vec4 h = vec4(0.0);
	wsum = 0.0;
	for (int j = 0; j < 16; j++) {
		ivec2 o = ivec2(j & 3, j >> 2);
		float w = wx[o.x] * wy[o.y];
		bool corner = (o.x == 0 || o.x == 3) && (o.y == 0 || o.y == 3);
		if (w == 0.0 || corner || !inside(b + o - 1))
			continue;
		h += w * imageLoad(hist_prev, b + o - 1);
		wsum += w;
	}
	return h;
}

void main()
{
	ivec2 pix = ivec2(gl_GlobalInvocationID.xy);
	if (!inside(pix))
		return;
	vec3 cur = to_ycocg(load_current(pix));
	vec3 m1 = vec3(0.0), m2 = vec3(0.0), lo = cur, hi = cur;
	for (int dy = -1; dy <= 1; dy++)
		for (int dx = -1; dx <= 1; dx++) {
			vec3 c = to_ycocg(load_current(pix + ivec2(dx, dy)));
			m1 += c;
			m2 += c * c;
			lo = min(lo, c);
			hi = max(hi, c);
		}
	m1 /= 9.0;
	vec3 sigma = sqrt(max(m2 / 9.0 - m1 * m1, vec3(0.0)));
	float gamma = uintBitsToFloat(pc.flags.y); // --taa-gamma
	vec3 blo = max(lo, m1 - gamma * sigma), bhi = min(hi, m1 + gamma * sigma);

	// the history at the pixel centre moved by the motion
	vec4 h = vec4(0.0);
	float wsum = 0.0;
	vec2 mv = taa_motion(pix);
	if ((pc.flags.x & TAA_FLAG_HISTORY) != 0u && !any(isnan(mv)) && !any(isinf(mv)))
		h = load_history(vec2(pix) + mv, wsum);
	vec3 res;
	float n = 1.0, moved = 0.0;
	if (wsum > 0.5) { // most of the footprint on screen
		h /= wsum;
		vec3 hy = to_ycocg(h.rgb), hc = clip_box(blo, bhi, hy);
		moved = min(length(hy - hc) / max(hy.x, 1e-6), 1.0);
		n = clamp(h.a + 1.0, 1.0, TAA_MAX_HISTORY); // a ringing length stays a length
		float a = max(TAA_ALPHA, 1.0 / n);
		res = from_ycocg(mix(hc, cur, a));
	} else {
		res = from_ycocg(cur); // first frame, or the history came from off screen
	}
	res = max(res, vec3(0.0)); // the YCoCg round trip can leave -1e-8
	if ((pc.flags.x & TAA_FLAG_OUT) != 0u)
		imageStore(out_img, pix, vec4(res, moved)); // a: how far the clip moved the history (--view taa)
	imageStore(hist_cur, pix, vec4(min(res, vec3(65504.0)), n)); // rgba16f's largest finite value
}
