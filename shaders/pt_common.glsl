// pt_common.glsl: what the path tracer's stages share: payload, RNG, ray offset.
#ifndef PT_COMMON_GLSL
#define PT_COMMON_GLSL

// What closest-hit hands back to raygen: the surface, in world space.
struct HitPayload {
	vec4 pos_t;   // xyz world position, w = hit distance or PT_MISS_T
	vec4 ng_mat;  // xyz geometric normal (front side = counter-clockwise), w = material index bits
	vec4 ns;      // xyz shading normal (interpolated), w instance index bits (the traced G-buffer)
	vec4 tri;     // x mesh-local triangle bits, yz barycentrics (of vertices 1, 2): the surface sample temporal gradients re-shade
};

// PCG hash (Jarzynski & Olano 2020): a good 32-bit mix in 6 ops.
uint pcg_hash(uint v)
{
	uint s = v * 747796405u + 2891336453u;
	uint w = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
	return (w >> 22u) ^ w;
}

float rng_next(inout uint state)
{
	state = pcg_hash(state);
	return float(state >> 8) * (1.0 / 16777216.0); // [0, 1)
}

// Offsets p off the surface along n (the side the next ray leaves from) by a
// fixed number of ulps of the largest coordinate: the hit point's rounding
// error grows with its magnitude, so a scale-free offset keeps a scene
// translated by 1e4 or scaled by 1e-3 free of acne without leaking light.
vec3 offset_ray(vec3 p, vec3 n)
{
	float m = max(max(abs(p.x), abs(p.y)), abs(p.z));
	return p + n * max(m * PT_RAY_OFFSET, 1e-30);
}

#endif
