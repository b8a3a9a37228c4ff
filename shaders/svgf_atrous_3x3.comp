#version 460
// svgf_atrous_3x3.comp: a 3x3 linear-spline a-trous step, 9 taps for 25
// (--atrous-kernel 3x3; Q2RTX's A-SVGF filters this way)
#extension GL_GOOGLE_include_directive : require
#define ATROUS_RADIUS 1
#include "svgf_atrous.glsl"
