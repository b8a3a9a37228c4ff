// pt_surface.glsl: a triangle hit turned into the world-space surface the
// shading reads (HitPayload), and the loads of the scene's data that the
// shading makes. Both traversal back ends use it: pt.rchit with the
// pipeline's hit attributes, pt_compute.comp with its own.
// The loads: storage buffers (B_INSTANCES .. B_INDICES), or with PT_TEXELS
// (the compute tracer where the device allows, bvhaccel.h) uniform texel
// buffers over the same memory (B_TX_*): llvmpipe fetches a texel for its
// 8 lanes in one call, where a storage buffer costs a bounds-checked load
// per lane and 32-bit word. Either way the shading sees the same values.
#ifndef PT_SURFACE_GLSL
#define PT_SURFACE_GLSL

#include "pt_common.glsl"

// inst_model: object to world; inst_normal3: its inverse transpose
// (normals); inst_to_object: the first three columns of that, so v * m =
// inverse(model) * v (the ray into object space); tri_indices: the
// vertices of the triangle whose first index is first (a multiple of 3),
// mesh-local.
#ifdef PT_TEXELS
layout(set = 0, binding = B_TX_INSTANCES) uniform utextureBuffer instance_texels;
layout(set = 0, binding = B_TX_MATERIALS) uniform utextureBuffer material_texels;
layout(set = 0, binding = B_TX_POSITIONS) uniform textureBuffer position_texels;
layout(set = 0, binding = B_TX_NORMALS) uniform textureBuffer normal_texels;
layout(set = 0, binding = B_TX_INDICES) uniform utextureBuffer index_texels;

const int INST_TEXELS = 13; // InstanceData: model, to_prev, normal_model (4 each), info
const int MAT_TEXELS = 3;   // MaterialData: albedo, emission, info

// column c of instance i's matrix k (0 model, 1 to_prev, 2 normal_model)
vec4 inst_column(uint i, int k, int c) { return uintBitsToFloat(texelFetch(instance_texels, int(i) * INST_TEXELS + 4 * k + c)); }
mat4 inst_matrix(uint i, int k)
{
	return mat4(inst_column(i, k, 0), inst_column(i, k, 1), inst_column(i, k, 2), inst_column(i, k, 3));
}
mat4 inst_model(uint i) { return inst_matrix(i, 0); }
mat3 inst_normal3(uint i) { return mat3(inst_column(i, 2, 0).xyz, inst_column(i, 2, 1).xyz, inst_column(i, 2, 2).xyz); }
mat3x4 inst_to_object(uint i) { return mat3x4(inst_column(i, 2, 0), inst_column(i, 2, 1), inst_column(i, 2, 2)); }
uvec4 inst_info(uint i) { return texelFetch(instance_texels, int(i) * INST_TEXELS + 12); }
MaterialData material_at(uint m)
{
	int k = int(m) * MAT_TEXELS;
	return MaterialData(uintBitsToFloat(texelFetch(material_texels, k)),
			    uintBitsToFloat(texelFetch(material_texels, k + 1)), texelFetch(material_texels, k + 2));
}
vec3 vert_position(uint v) { return texelFetch(position_texels, int(v)).xyz; }
vec3 vert_normal(uint v) { return texelFetch(normal_texels, int(v)).xyz; }
uvec3 tri_indices(uint first) { return texelFetch(index_texels, int(first / 3u)).xyz; }
#else
layout(set = 0, binding = B_INSTANCES, std430) readonly buffer Instances { InstanceData instances[]; };
layout(set = 0, binding = B_MATERIALS, std430) readonly buffer Materials { MaterialData materials[]; };
layout(set = 0, binding = B_POSITIONS, std430) readonly buffer Positions { float positions[]; };
layout(set = 0, binding = B_NORMALS, std430) readonly buffer Normals { float normals[]; };
layout(set = 0, binding = B_INDICES, std430) readonly buffer Indices { uint indices[]; };

mat4 inst_model(uint i) { return instances[i].model; }
mat3 inst_normal3(uint i) { return mat3(instances[i].normal_model); }
mat3x4 inst_to_object(uint i) { return mat3x4(instances[i].normal_model); }
uvec4 inst_info(uint i) { return instances[i].info; }
MaterialData material_at(uint m) { return materials[m]; }
vec3 vert_position(uint v) { return vec3(positions[3u * v], positions[3u * v + 1u], positions[3u * v + 2u]); }
vec3 vert_normal(uint v) { return vec3(normals[3u * v], normals[3u * v + 1u], normals[3u * v + 2u]); }
uvec3 tri_indices(uint first) { return uvec3(indices[first], indices[first + 1u], indices[first + 2u]); }
#endif

// Triangle prim (mesh-local) of instance inst_id, hit at barycentrics bary
// (of vertices 1 and 2) at distance t; o2w is the instance's object to world.
HitPayload surface_at(uint inst_id, uint prim, vec2 bary, float t, mat4x3 o2w)
{
	uvec4 info = inst_info(inst_id);
	uvec3 v = tri_indices(info.y + 3u * prim) + info.z;
	vec3 w = vec3(1.0 - bary.x - bary.y, bary.x, bary.y);
	// world vertices: the position from barycentrics is exact to the
	// triangle's own rounding, unlike origin + t * dir
	vec3 p0 = o2w * vec4(vert_position(v.x), 1.0);
	vec3 p1 = o2w * vec4(vert_position(v.y), 1.0);
	vec3 p2 = o2w * vec4(vert_position(v.z), 1.0);
	vec3 pos = p0 * w.x + p1 * w.y + p2 * w.z;
	vec3 ng = normalize(cross(p1 - p0, p2 - p0));
	vec3 n = vert_normal(v.x) * w.x + vert_normal(v.y) * w.y + vert_normal(v.z) * w.z;
	vec3 ns = normalize(inst_normal3(inst_id) * n);
	if (any(isnan(ns)))
		ns = ng;
	HitPayload h;
	h.pos_t = vec4(pos, t);
	h.ng_mat = vec4(ng, uintBitsToFloat(info.x));
	h.ns = vec4(ns, uintBitsToFloat(inst_id));
	h.tri = vec4(uintBitsToFloat(prim), bary, 0.0);
	return h;
}

#endif
