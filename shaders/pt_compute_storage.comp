#version 460
// pt_compute_storage.comp: the compute tracer (pt_compute.glsl), its loads
// from storage buffers: where the scene does not fit the device's texel
// buffers (bvhaccel.h).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_image_load_formatted : require // demodulation reads the id image: r16ui or r32ui
#include "pt_compute.glsl"
