#version 460
// svgf_atrous_3x3t.comp: the 3x3 a-trous step tiled in workgroup memory,
// variance prefilter at step 1 (--atrous-kernel 3x3-tiled)
#extension GL_GOOGLE_include_directive : require
#define ATROUS_RADIUS 1
#define ATROUS_VAR_ONCE
#include "svgf_atrous_tiled.glsl"
