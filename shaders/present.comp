#version 460
// present.comp: the rendered image scaled to the display, aspect kept
// (letterbox or pillarbox bars in black), written as XRGB8888 words into a
// linear buffer: a host-visible copy buffer, or the scanout buffer itself
// when its dma-buf was imported, or a device buffer copied into a
// VK_KHR_display swapchain image (stride.y: red in the low byte for RGBA
// formats; stride.z: bits OR-ed into every word, opaque alpha). Nearest-neighbour: a tiny internal
// resolution stays crisp, and each screen pixel is exactly a rendered one.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = PT_WORKGROUP_X, local_size_y = PT_WORKGROUP_Y) in;
layout(set = 0, binding = 0, rgba8) uniform readonly image2D src;
layout(set = 0, binding = 1, std430) writeonly buffer Dst { uint pixels[]; };
layout(push_constant) uniform Push {
	uvec4 sizes;  // src w, src h, dst w, dst h
	uvec4 rect;   // x0, y0, w, h of the image on the display
	uvec4 stride; // x: row stride in words, y: swap red and blue, z: OR mask
};

void main()
{
	uvec2 p = gl_GlobalInvocationID.xy;
	if (p.x >= sizes.z || p.y >= sizes.w)
		return;
	uint word = 0u;
	if (p.x >= rect.x && p.y >= rect.y && p.x < rect.x + rect.z && p.y < rect.y + rect.w) {
		uvec2 s = min(((p - rect.xy) * sizes.xy) / rect.zw, sizes.xy - 1u);
		uvec4 c = uvec4(clamp(imageLoad(src, ivec2(s)) * 255.0 + 0.5, 0.0, 255.0));
		word = stride.y != 0u ? (c.b << 16) | (c.g << 8) | c.r : (c.r << 16) | (c.g << 8) | c.b;
	}
	pixels[p.y * stride.x + p.x] = word | stride.z;
}
