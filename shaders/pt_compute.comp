#version 460
// pt_compute.comp: the compute tracer (pt_compute.glsl), its loads from
// uniform texel buffers.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_EXT_shader_image_load_formatted : require // demodulation reads the id image: r16ui or r32ui
#define PT_TEXELS
#include "pt_compute.glsl"
