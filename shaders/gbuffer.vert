#version 460
// gbuffer.vert: vertex pulling from the path tracer's own buffers (one draw
// per instance, firstInstance = instance index), so the raster sees exactly
// the triangles and transforms the rays see.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(set = 0, binding = GB_B_FRAME, std140) uniform Frame { FrameUniforms u; };
#include "camera.glsl"
layout(set = 0, binding = GB_B_INSTANCES, std430) readonly buffer Instances { InstanceData instances[]; };
layout(set = 0, binding = GB_B_POSITIONS, std430) readonly buffer Positions { float positions[]; };
layout(set = 0, binding = GB_B_NORMALS, std430) readonly buffer Normals { float normals[]; };
layout(set = 0, binding = GB_B_INDICES, std430) readonly buffer Indices { uint indices[]; };

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out float v_depth;
layout(location = 5) flat out vec3 v_ng;
layout(location = 6) flat out uint v_inst;

vec3 fetch(uint v, bool normal)
{
	uint i = 3u * v;
	return normal ? vec3(normals[i], normals[i + 1u], normals[i + 2u])
		      : vec3(positions[i], positions[i + 1u], positions[i + 2u]);
}

void main()
{
	uint id = uint(gl_InstanceIndex);
	InstanceData inst = instances[id];
	uint tri = uint(gl_VertexIndex) / 3u;
	uint corner = uint(gl_VertexIndex) - 3u * tri;
	uint base = inst.info.y + 3u * tri;
	// all three corners: the geometric normal as pt.rchit computes it
	vec3 p[3];
	for (uint k = 0u; k < 3u; k++)
		p[k] = (inst.model * vec4(fetch(indices[base + k] + inst.info.z, false), 1.0)).xyz;
	uint v = indices[base + corner] + inst.info.z;
	v_world = p[corner];
	v_normal = mat3(inst.normal_model) * fetch(v, true);
	v_ng = normalize(cross(p[1] - p[0], p[2] - p[0]));
	v_inst = id;
	v_depth = -(u.view * vec4(v_world, 1.0)).z;
	// the jittered projection: the surface at pixel position c + jitter lands
	// on the centre c, as pt.rgen's ray through c + jitter meets it
	vec4 clip = u.view_proj * vec4(v_world, 1.0);
	gl_Position = clip;
	gl_Position.xy -= frame_jitter() * 2.0 / vec2(u.size.xy) * clip.w;
}
