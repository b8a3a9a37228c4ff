#version 460
// pt.rchit: turns a triangle hit into a world-space surface for raygen.
#extension GL_EXT_ray_tracing : require
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "pt_common.glsl"

layout(set = 0, binding = B_INSTANCES, std430) readonly buffer Instances { InstanceData instances[]; };
layout(set = 0, binding = B_POSITIONS, std430) readonly buffer Positions { float positions[]; };
layout(set = 0, binding = B_NORMALS, std430) readonly buffer Normals { float normals[]; };
layout(set = 0, binding = B_INDICES, std430) readonly buffer Indices { uint indices[]; };

layout(location = 0) rayPayloadInEXT HitPayload hit;
hitAttributeEXT vec2 bary;

vec3 fetch(uint v, bool normal)
{
	uint i = 3u * v;
	return normal ? vec3(normals[i], normals[i + 1u], normals[i + 2u])
		      : vec3(positions[i], positions[i + 1u], positions[i + 2u]);
}

void main()
{
	InstanceData inst = instances[gl_InstanceCustomIndexEXT];
	uint base = inst.info.y + 3u * uint(gl_PrimitiveID);
	uint v0 = indices[base] + inst.info.z;
	uint v1 = indices[base + 1u] + inst.info.z;
	uint v2 = indices[base + 2u] + inst.info.z;
	vec3 w = vec3(1.0 - bary.x - bary.y, bary.x, bary.y);
	// world vertices: the position from barycentrics is exact to the
	// triangle's own rounding, unlike origin + t * dir
	vec3 p0 = gl_ObjectToWorldEXT * vec4(fetch(v0, false), 1.0);
	vec3 p1 = gl_ObjectToWorldEXT * vec4(fetch(v1, false), 1.0);
	vec3 p2 = gl_ObjectToWorldEXT * vec4(fetch(v2, false), 1.0);
	vec3 pos = p0 * w.x + p1 * w.y + p2 * w.z;
	vec3 ng = normalize(cross(p1 - p0, p2 - p0));
	vec3 n = fetch(v0, true) * w.x + fetch(v1, true) * w.y + fetch(v2, true) * w.z;
	vec3 ns = normalize(mat3(inst.normal_model) * n);
	if (any(isnan(ns)))
		ns = ng;
	hit.pos_t = vec4(pos, gl_HitTEXT);
	hit.ng_mat = vec4(ng, uintBitsToFloat(inst.info.x));
	hit.ns = vec4(ns, uintBitsToFloat(uint(gl_InstanceCustomIndexEXT)));
}
