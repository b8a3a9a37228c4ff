// svgf_remod.glsl: remodulation, the exact inverse of pt.rgen's
// demodulation: the filtered illumination times the G-buffer albedo plus
// the emission of the visible surface. svgf_remodulate.comp runs it as a
// pass; the last a-trous iteration runs it itself where nothing reads the
// filtered illumination (SV_FLAG_FINAL: one full-image store and pass less,
// and on lavapipe a store of rgba32f costs four scalar stores a lane).
#ifndef SVGF_REMOD_GLSL
#define SVGF_REMOD_GLSL

layout(set = 0, binding = SV_B_ALBEDO, rgba8) uniform readonly image2D albedo;
layout(set = 0, binding = SV_B_EMISSION, r11f_g11f_b10f) uniform readonly image2D emission;

// SV_FLAG_REMODULATE off (the test hook): c as it is
vec4 remodulate(ivec2 pix, vec3 c)
{
	if ((pc.q.x & SV_FLAG_REMODULATE) != 0u)
		c = max(imageLoad(albedo, pix).rgb, vec3(GB_ALBEDO_MIN)) * c + imageLoad(emission, pix).rgb;
	return vec4(finite3(c) ? c : vec3(0.0), 1.0);
}

#endif
