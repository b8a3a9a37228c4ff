#version 460
// gbuffer.frag: per pixel linear depth and its screen gradient, the shading
// normal as the path tracer uses it (two-sided), instance id; the id says
// which side is seen (the albedo and emission come from its material:
// gbuffer_pack.glsl; the motion is derived from depth and id:
// gbuffer_motion.glsl).
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "gbuffer_pack.glsl"

layout(set = 0, binding = GB_B_FRAME, std140) uniform Frame { FrameUniforms u; };
layout(set = 0, binding = GB_B_INSTANCES, std430) readonly buffer Instances { InstanceData instances[]; };

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in float v_depth;
layout(location = 5) flat in vec3 v_ng;
layout(location = 6) flat in uint v_inst;

// the attachments in gbuffer.c's order (GB_ATT_*)
layout(location = 0) out float o_depth;
layout(location = 1) out vec2 o_normal;
layout(location = 2) out uint o_id;
layout(location = 3) out float o_grad;

void main()
{
	vec3 dir = v_world - u.camera_pos.xyz;
	bool front = dot(dir, v_ng) < 0.0;
	vec3 nf = front ? v_ng : -v_ng;
	vec3 ns = normalize(v_normal);
	if (any(isnan(ns)))
		ns = nf;
	ns = dot(ns, nf) < 0.0 ? reflect(ns, nf) : ns;
	o_depth = v_depth;
	o_normal = oct_encode(ns);
	o_id = gb_id_pack(v_inst, front);
	o_grad = grad_pack(fwidth(v_depth)).x;
}
