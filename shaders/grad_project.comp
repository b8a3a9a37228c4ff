#version 460
// grad_project.comp: forward projection of the temporal gradients' samples
// (A-SVGF, Schied et al. 2018, section 4). One thread a stratum of the
// previous frame: its kept surface sample (instance, triangle,
// barycentrics) at this frame's transform, projected into this frame; where
// the G-buffer sees that surface there (same instance, depth within the
// temporal pass's tolerance) the sample's key goes into the stratum it
// lands in. The tracer then re-shades it with last frame's seed.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_image_load_formatted : require // the id image: r16ui or r32ui
#include "shared.h"
#include "pt_surface.glsl"
#include "grad_common.glsl"

layout(local_size_x = PT_WORKGROUP_X, local_size_y = PT_WORKGROUP_Y) in;
layout(set = 0, binding = B_FRAME, std140) uniform Frame { FrameUniforms u; };
layout(set = 0, binding = B_GB_DEPTH, r32f) uniform readonly image2D gb_depth;
layout(set = 0, binding = B_GB_ID) uniform readonly uimage2D gb_id;
layout(set = 0, binding = B_GB_GM, r16f) uniform readonly image2D gb_gm;
layout(set = 0, binding = B_GRAD_SRC_PREV, rgba32ui) uniform readonly uimage2D grad_src_prev;
layout(set = 0, binding = B_GRAD_SAMPLES, r32ui) uniform uimage2D grad_samples;
layout(push_constant) uniform Push { GradPush pc; }; // shared.h

void main()
{
	uvec2 gw = grad_grid(u.size.xy);
	uvec2 st = gl_GlobalInvocationID.xy;
	if (any(greaterThanEqual(st, gw)) || (pc.q.x & GRAD_FLAG_HISTORY) == 0u)
		return;
	uvec4 src = imageLoad(grad_src_prev, ivec2(st));
	if (src.x == 0u)
		return; // the kept sample saw the background
	uint inst = src.x - 1u;
	HitPayload h = surface_at(inst, src.y, vec2(uintBitsToFloat(src.z), uintBitsToFloat(src.w)), 0.0,
				  mat4x3(instances[inst].model));
	vec4 cc = u.view_proj * vec4(h.pos_t.xyz, 1.0);
	if (cc.w <= 0.0)
		return; // behind the camera now
	vec2 sp = (cc.xy / cc.w * 0.5 + 0.5) * vec2(u.size.xy);
	if (any(lessThan(sp, vec2(0.0))) || any(greaterThanEqual(sp, vec2(u.size.xy))))
		return;
	ivec2 c = ivec2(sp);
	if ((imageLoad(gb_id, c).x >> 1) != src.x)
		return; // another surface covers it (the id's low bit is the side seen: gb_id_pack)
	float z = -(u.view * vec4(h.pos_t.xyz, 1.0)).z;
	float zc = imageLoad(gb_depth, c).x, grad = imageLoad(gb_gm, c).x;
	if (!(abs(zc - z) <= 3.0 * grad + 0.01 * z))
		return; // occluded by the same instance (the temporal pass's test)
	imageAtomicMax(grad_samples, c / int(GRAD_STRATUM), grad_key(st.x + st.y * gw.x, uvec2(c)));
}
