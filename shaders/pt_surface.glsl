// pt_surface.glsl: a triangle hit turned into the world-space surface the
// shading reads (HitPayload). Both traversal back ends use it: pt.rchit with
// the pipeline's hit attributes, pt_compute.comp with its own.
#ifndef PT_SURFACE_GLSL
#define PT_SURFACE_GLSL

#include "pt_common.glsl"

layout(set = 0, binding = B_INSTANCES, std430) readonly buffer Instances { InstanceData instances[]; };
layout(set = 0, binding = B_POSITIONS, std430) readonly buffer Positions { float positions[]; };
layout(set = 0, binding = B_NORMALS, std430) readonly buffer Normals { float normals[]; };
layout(set = 0, binding = B_INDICES, std430) readonly buffer Indices { uint indices[]; };

vec3 mesh_fetch(uint v, bool normal)
{
	uint i = 3u * v;
	return normal ? vec3(normals[i], normals[i + 1u], normals[i + 2u])
		      : vec3(positions[i], positions[i + 1u], positions[i + 2u]);
}

// Triangle prim (mesh-local) of instance inst_id, hit at barycentrics bary
// (of vertices 1 and 2) at distance t; o2w is the instance's object to world.
HitPayload surface_at(uint inst_id, uint prim, vec2 bary, float t, mat4x3 o2w)
{
	InstanceData inst = instances[inst_id];
	uint base = inst.info.y + 3u * prim;
	uint v0 = indices[base] + inst.info.z;
	uint v1 = indices[base + 1u] + inst.info.z;
	uint v2 = indices[base + 2u] + inst.info.z;
	vec3 w = vec3(1.0 - bary.x - bary.y, bary.x, bary.y);
	// world vertices: the position from barycentrics is exact to the
	// triangle's own rounding, unlike origin + t * dir
	vec3 p0 = o2w * vec4(mesh_fetch(v0, false), 1.0);
	vec3 p1 = o2w * vec4(mesh_fetch(v1, false), 1.0);
	vec3 p2 = o2w * vec4(mesh_fetch(v2, false), 1.0);
	vec3 pos = p0 * w.x + p1 * w.y + p2 * w.z;
	vec3 ng = normalize(cross(p1 - p0, p2 - p0));
	vec3 n = mesh_fetch(v0, true) * w.x + mesh_fetch(v1, true) * w.y + mesh_fetch(v2, true) * w.z;
	vec3 ns = normalize(mat3(inst.normal_model) * n);
	if (any(isnan(ns)))
		ns = ng;
	HitPayload h;
	h.pos_t = vec4(pos, t);
	h.ng_mat = vec4(ng, uintBitsToFloat(inst.info.x));
	h.ns = vec4(ns, uintBitsToFloat(inst_id));
	h.tri = vec4(uintBitsToFloat(prim), bary, 0.0);
	return h;
}

#endif
