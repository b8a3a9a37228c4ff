#version 460
// resolve.comp: optional accumulation of frames (compensated sums), then
// exposure, tonemap and sRGB encoding into the 8-bit output.
// Tonemap: ACES filmic fit of Narkowicz (2015) on exposure-scaled linear
// radiance, then the sRGB transfer function (IEC 61966-2-1).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_image_load_formatted : require
#include "shared.h"

layout(local_size_x = PT_WORKGROUP_X, local_size_y = PT_WORKGROUP_Y) in;
layout(set = 0, binding = B_FRAME, std140) uniform Frame { FrameUniforms u; };
// rgba32f, or (TAA without readback) the TAA history's rgba16f: unformatted
layout(set = 0, binding = B_RESOLVE_IN) uniform readonly image2D radiance_in;
layout(set = 0, binding = B_ACCUM, rgba32f) uniform image2D accum;
layout(set = 0, binding = B_ACCUM_C, rgba32f) uniform image2D accum_c;
layout(set = 0, binding = B_OUTPUT, rgba8) uniform writeonly image2D output_ldr;
layout(set = 0, binding = B_RESOLVED, rgba32f) uniform writeonly image2D resolved;

layout(push_constant) uniform Push { ResolvePush pc; }; // shared.h

vec3 aces(vec3 x)
{
	return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

vec3 srgb_encode(vec3 c)
{
	return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, greaterThan(c, vec3(0.0031308)));
}

void main()
{
	ivec2 p = ivec2(gl_GlobalInvocationID.xy);
	if (p.x >= int(u.size.x) || p.y >= int(u.size.y))
		return;
	vec4 x = imageLoad(radiance_in, p);
	vec3 mean = x.rgb;
	if (pc.mode.x == 1u) {
		uint n = u.size.w; // frames summed before this one
		if ((u.size.z & FRAME_FLAG_ACCUM_RESET) != 0u)
			n = 0u;
		precise vec4 sum = n == 0u ? vec4(0.0) : imageLoad(accum, p);
		precise vec4 c = n == 0u ? vec4(0.0) : imageLoad(accum_c, p);
		if ((u.size.z & FRAME_FLAG_ACCUM_NAIVE) != 0u) {
			sum += x;
		} else {
			// Kahan: c keeps the low-order bits each addition loses
			precise vec4 y = x - c;
			precise vec4 t = sum + y;
			c = (t - sum) - y;
			sum = t;
		}
		imageStore(accum, p, sum);
		imageStore(accum_c, p, c);
		mean = (sum.rgb - c.rgb) / float(n + 1u);
	}
	if (pc.mode.y == 1u)
		imageStore(resolved, p, vec4(mean, 1.0));
	vec3 ldr = srgb_encode(aces(mean * exp2(u.params.x)));
	imageStore(output_ldr, p, vec4(ldr, 1.0));
}
