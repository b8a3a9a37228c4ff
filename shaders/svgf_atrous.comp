#version 460
// svgf_atrous.comp: the paper's 5x5 B3-spline a-trous step (--atrous-kernel 5x5)
#extension GL_GOOGLE_include_directive : require
#define ATROUS_RADIUS 2
#include "svgf_atrous.glsl"
