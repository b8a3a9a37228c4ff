// gbuffer_motion.glsl: the motion of a G-buffer pixel, derived where it is
// read (the temporal pass, TAA) from what the G-buffer keeps anyway: the
// pixel's point from its linear depth along this frame's (jittered) ray,
// its instance from the id, and the instance's move since the last frame
// (InstanceData.to_prev, from the host). Needs FrameUniforms as `u`,
// InstanceData[] as `instances` and camera.glsl.
// Cost on lavapipe, where this is per pixel and a storage-buffer load is a
// load a lane and 32-bit word: with the camera and every instance still
// (FRAME_FLAG_STILL_*, the host compares the bits) nothing is computed;
// with the instances still, no instance is loaded; else one mat4.
#ifndef GBUFFER_MOTION_GLSL
#define GBUFFER_MOTION_GLSL

// Offset (pixels; x right, y down) from pixel pix to where its surface
// point (linear depth z, G-buffer id; 0 = sky) was in the previous frame;
// 0 on the sky. Without jitter: the history is the pixel's (README,
// Antialiasing), so a still pixel gets exactly 0.
vec2 gb_motion(ivec2 pix, float z, uint id)
{
	const uint still = FRAME_FLAG_STILL_CAMERA | FRAME_FLAG_STILL_INSTANCES;
	if ((u.size.z & still) == still || id == 0u || !(z > 0.0))
		return vec2(0.0);
	vec2 size = vec2(u.size.xy);
	vec3 d = camera_ray(vec2(pix) + 0.5 + frame_jitter(), size);
	vec4 x = vec4(u.camera_pos.xyz + d * (z / -(u.view * vec4(d, 0.0)).z), 1.0);
	vec4 prev = x;
	if ((u.size.z & FRAME_FLAG_STILL_INSTANCES) == 0u)
		prev = instances[gb_id_instance(id)].to_prev * x; // the identity's is x exactly
	vec4 cc = u.view_proj * x, pc = u.prev_view_proj * prev;
	return (pc.xy / pc.w - cc.xy / cc.w) * 0.5 * size;
}

#endif
