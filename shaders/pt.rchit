#version 460
// pt.rchit: turns a triangle hit into a world-space surface for raygen.
#extension GL_EXT_ray_tracing : require
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "pt_surface.glsl"

layout(location = 0) rayPayloadInEXT HitPayload hit;
hitAttributeEXT vec2 bary;

void main()
{
	hit = surface_at(uint(gl_InstanceCustomIndexEXT), uint(gl_PrimitiveID), bary, gl_HitTEXT,
			 gl_ObjectToWorldEXT);
}
