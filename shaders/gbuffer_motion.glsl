// gbuffer_motion.glsl: the motion of a G-buffer pixel, derived where it is
// read (the temporal pass, TAA) from what the G-buffer keeps anyway: the
// pixel's point from its linear depth along this frame's (jittered) ray,
// its instance from the id, and the instance's transforms of this frame and
// the last (InstanceData: model, prev_model). Needs FrameUniforms as `u`,
// InstanceData[] as `instances` and camera.glsl.
#ifndef GBUFFER_MOTION_GLSL
#define GBUFFER_MOTION_GLSL

// Offset (pixels; x right, y down) from pixel pix to where its surface
// point (linear depth z, G-buffer id; 0 = sky) was in the previous frame;
// 0 on the sky. Without jitter: the history is the pixel's (README,
// Antialiasing), so a still pixel gets exactly 0.
vec2 gb_motion(ivec2 pix, float z, uint id)
{
	if (id == 0u || !(z > 0.0))
		return vec2(0.0);
	vec2 size = vec2(u.size.xy);
	vec3 d = camera_ray(vec2(pix) + 0.5 + frame_jitter(), size);
	vec3 x = u.camera_pos.xyz + d * (z / -(u.view * vec4(d, 0.0)).z);
	InstanceData inst = instances[gb_id_instance(id)];
	vec3 prev = x;
	if (inst.prev_model != inst.model)
		prev = (inst.prev_model * (inverse(inst.model) * vec4(x, 1.0))).xyz;
	vec4 cc = u.view_proj * vec4(x, 1.0), pc = u.prev_view_proj * vec4(prev, 1.0);
	return (pc.xy / pc.w - cc.xy / cc.w) * 0.5 * size;
}

#endif
