// svgf_common.glsl: what the SVGF compute passes share.
#ifndef SVGF_COMMON_GLSL
#define SVGF_COMMON_GLSL

layout(local_size_x = PT_WORKGROUP_X, local_size_y = PT_WORKGROUP_Y) in;
layout(set = 0, binding = SV_B_FRAME, std140) uniform Frame { FrameUniforms u; };
// p: colour alpha, moments alpha, sigma_z, sigma_l; q: SV_FLAG_*, a-trous step, sigma_n bits
layout(push_constant) uniform Push { SvgfPush pc; }; // shared.h

float luminance(vec3 c)
{
	return dot(c, vec3(0.2126, 0.7152, 0.0722)); // Rec. 709
}

bool finite3(vec3 v)
{
	return !any(isnan(v)) && !any(isinf(v));
}

bool finite4(vec4 v)
{
	return !any(isnan(v)) && !any(isinf(v));
}

bool inside(ivec2 q)
{
	return all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, ivec2(u.size.xy)));
}

layout(constant_id = SV_SC_SIGMA_N_PAPER) const bool sc_sigma_n_paper = true;

// normal edge-stopping weight max(dot, 0)^sigma_n: the paper's 128 = 2^7 is
// seven squarings instead of pow's exp2(128 log2 x)
float normal_weight(vec3 a, vec3 b)
{
	float w = max(dot(a, b), 0.0);
	if (!sc_sigma_n_paper)
		return pow(w, uintBitsToFloat(pc.q.z));
	w *= w;
	w *= w;
	w *= w;
	w *= w;
	w *= w;
	w *= w;
	return w * w;
}

// depth edge-stopping scale: screen gradient times tap distance, plus a
// relative floor so a surface facing the camera (gradient 0) still filters
float depth_sigma(float z, float grad, float dist)
{
	return pc.p.z * grad * dist + 1e-3 * abs(z) + 1e-20;
}

// >>a-trous (svgf_atrous_3x3.comp): exp(-x) as exp2(-x log2(e)), log2(e)
// folded into the per-pixel reciprocals
const float ATROUS_LOG2E = 1.4426950408889634;

// depth_sigma(z, grad, step * r) = a r + b for the taps' radii r = |(x, y)|,
// indexed by atrous_radius_index
void atrous_inv_z(float grad, float z, int step, out float inv_z[6])
{
	float za = pc.p.z * grad * float(step), zb = 1e-3 * abs(z) + 1e-20;
	inv_z[0] = 0.0;
	inv_z[1] = ATROUS_LOG2E / (za + zb);
	inv_z[2] = ATROUS_LOG2E / (za * 1.4142135623730951 + zb);
	inv_z[3] = ATROUS_LOG2E / (za * 2.0 + zb);
	inv_z[4] = ATROUS_LOG2E / (za * 2.23606797749979 + zb);
	inv_z[5] = ATROUS_LOG2E / (za * 2.8284271247461903 + zb);
}

// tap (x, y)'s radius index, |x|, |y| <= 2: x^2 + y^2 = 1 2 4 5 8 -> 1..5
int atrous_radius_index(int x, int y)
{
	int ri = x * x + y * y;
	return ri == 1 ? 1 : ri == 2 ? 2 : ri == 4 ? 3 : ri == 5 ? 4 : 5;
}

// a tap's weight: kernel weight kh times the normal, depth and luminance
// edge-stopping terms (Schied et al. 2017, eq. 3-6)
float atrous_weight(float kh, vec4 ni, vec4 nq, float inv_z, float lc, vec3 cq, float inv_l)
{
	float e = abs(ni.w - nq.w) * inv_z + abs(lc - luminance(cq)) * inv_l;
	return kh * normal_weight(ni.xyz, nq.xyz) * exp2(-e);
}

#endif
