#version 460
// grad_filter.comp: the temporal gradients into a per-pixel alpha (A-SVGF,
// Schied et al. 2018, section 5; the normalisation as Quake II RTX's
// asvgf_gradient_img.comp). One thread a stratum, GRAD_ITERATIONS
// dispatches: the first turns each re-shaded sample (new and old
// luminance) into (|new - old| / max(new, old), 1), its relative change
// with weight 1, strata without one into (0, 0); each iteration sums both
// with the a-trous kernel (1/4, 1/2, 1/4 per axis at steps 1, 2, 4, ...
// strata); the last writes lambda, the mean relative change around the
// stratum less GRAD_LAMBDA_FLOOR (rescaled to [0, 1]): 0 where nothing
// changed (a re-shade with last frame's random numbers of an unchanged
// scene is the same path), 1 where the light is gone. Each sample counts
// once whatever its brightness, so one bright path that now misses a
// moving light (a firefly of the gradient) moves lambda no more than a dim
// one.
// Iteration k reads the raw gradient (k = 0), ping (k odd) or pong (k even)
// and writes ping (k even), pong (k odd) or, last, the alpha image.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "grad_common.glsl"

layout(local_size_x = PT_WORKGROUP_X, local_size_y = PT_WORKGROUP_Y) in;
layout(set = 0, binding = B_FRAME, std140) uniform Frame { FrameUniforms u; };
layout(set = 0, binding = B_GRAD, rg32f) uniform readonly image2D grad_raw;
layout(set = 0, binding = B_GRAD_PING, rg32f) uniform image2D grad_ping;
layout(set = 0, binding = B_GRAD_PONG, rg32f) uniform image2D grad_pong;
layout(set = 0, binding = B_GRAD_ALPHA, r16f) uniform writeonly image2D grad_alpha;
layout(push_constant) uniform Push { GradPush pc; }; // shared.h

vec2 tap(ivec2 q, uint it)
{
	if (it == 0u) {
		vec2 g = imageLoad(grad_raw, q).xy;
		float m = max(g.x, g.y);
		return m > 0.0 ? vec2(abs(g.x - g.y) / max(m, GRAD_MIN_LUM), 1.0) : vec2(0.0);
	}
	return (it & 1u) == 1u ? imageLoad(grad_ping, q).xy : imageLoad(grad_pong, q).xy;
}

void main()
{
	ivec2 gw = ivec2(grad_grid(u.size.xy));
	ivec2 st = ivec2(gl_GlobalInvocationID.xy);
	if (any(greaterThanEqual(st, gw)))
		return;
	uint it = pc.q.y;
	int step = int(pc.q.z);
	const float k[2] = float[2](0.5, 0.25);
	vec2 sum = vec2(0.0);
	for (int dy = -1; dy <= 1; dy++)
		for (int dx = -1; dx <= 1; dx++) {
			ivec2 q = st + ivec2(dx, dy) * step;
			if (all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, gw)))
				sum += k[abs(dx)] * k[abs(dy)] * tap(q, it);
		}
	if (pc.q.w != 0u) {
		// both sums carry the same weights: their ratio is the weighted mean
		float mean_change = sum.y > 0.0 ? sum.x / sum.y : 0.0;
		float lambda = clamp((mean_change - GRAD_LAMBDA_FLOOR) / (1.0 - GRAD_LAMBDA_FLOOR), 0.0, 1.0);
		imageStore(grad_alpha, st, vec4(lambda));
	} else if ((it & 1u) == 0u) {
		imageStore(grad_ping, st, vec4(sum, 0.0, 0.0));
	} else {
		imageStore(grad_pong, st, vec4(sum, 0.0, 0.0));
	}
}
