#version 460
// svgf_atrous_5x5t.comp: the 5x5 a-trous step tiled in workgroup memory,
// variance prefilter at step 1 (--atrous-kernel 5x5-tiled)
#extension GL_GOOGLE_include_directive : require
#define ATROUS_RADIUS 2
#define ATROUS_VAR_ONCE
#include "svgf_atrous_tiled.glsl"
