#version 460
// pt.rmiss: nothing was hit; the background is black.
#extension GL_EXT_ray_tracing : require
#extension GL_GOOGLE_include_directive : require
#include "shared.h"
#include "pt_common.glsl"

layout(location = 0) rayPayloadInEXT HitPayload hit;

void main()
{
	hit.pos_t = vec4(0.0, 0.0, 0.0, PT_MISS_T);
}
