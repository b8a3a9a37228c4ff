#version 460
// present.comp: the rendered image scaled to the display, aspect kept
// (letterbox or pillarbox bars in black), written as XRGB8888 words into a
// linear buffer: a host-visible copy buffer, or the scanout buffer itself
// when its dma-buf was imported, or a device buffer copied into a
// VK_KHR_display swapchain image (pc.stride.y: red in the low byte for RGBA
// formats; pc.stride.z: bits OR-ed into every word, opaque alpha). Nearest-neighbour: a tiny internal
// resolution stays crisp, and each screen pixel is exactly a rendered one.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = PT_WORKGROUP_X, local_size_y = PT_WORKGROUP_Y) in;
layout(set = 0, binding = 0, rgba8) uniform readonly image2D src;
layout(set = 0, binding = 1, std430) writeonly buffer Dst { uint pixels[]; };
layout(push_constant) uniform Push { PresentPush pc; }; // shared.h

void main()
{
	uvec2 p = gl_GlobalInvocationID.xy;
	if (p.x >= pc.sizes.z || p.y >= pc.sizes.w)
		return;
	uint word = 0u;
	if (p.x >= pc.rect.x && p.y >= pc.rect.y && p.x < pc.rect.x + pc.rect.z && p.y < pc.rect.y + pc.rect.w) {
		uvec2 s = min(((p - pc.rect.xy) * pc.sizes.xy) / pc.rect.zw, pc.sizes.xy - 1u);
		uvec4 c = uvec4(clamp(imageLoad(src, ivec2(s)) * 255.0 + 0.5, 0.0, 255.0));
		word = pc.stride.y != 0u ? (c.b << 16) | (c.g << 8) | c.r : (c.r << 16) | (c.g << 8) | c.b;
	}
	pixels[p.y * pc.stride.x + p.x] = word | pc.stride.z;
}
