// pt_shade.glsl: the path tracer's shading, whatever traces the rays.
// Camera rays, materials, next event estimation with MIS (SC_NEE), Russian
// roulette, split lighting, the traced G-buffer (SC_GBUFFER) and SVGF's
// demodulation, one thread a pixel: pt_shade_pixel(). The includer is a
// traversal back end and defines, before or after including this file:
//   HitPayload trace_closest(vec3 org, vec3 dir): the nearest hit in
//     (0, inf) as a world-space surface (pt_surface.glsl), or pos_t.w =
//     PT_MISS_T;
//   bool trace_occluded(vec3 org, vec3 dir, float tmax): whether anything
//     lies in (0, tmax) (shadow rays: any hit will do).
// pt.rgen implements them with traceRayEXT, pt_compute.comp with faust's
// own BVH (bvh.h).
// Bounce convention: --bounces B traces the primary ray and up to B more
// segments; emission is collected at every hit, so a camera inside a closed
// diffuse sphere (albedo rho, emission Le) sees Le * sum_{k=0..B} rho^k.
#ifndef PT_SHADE_GLSL
#define PT_SHADE_GLSL

#include "pt_surface.glsl"
#include "gbuffer_pack.glsl"
#include "grad_common.glsl"

layout(constant_id = SC_MIRRORS) const bool sc_mirrors = true;
layout(constant_id = SC_EMISSIVE) const bool sc_emissive = true;
layout(constant_id = SC_RUSSIAN_ROULETTE) const bool sc_rr = false;
layout(constant_id = SC_COUNT_RAYS) const bool sc_count_rays = false;
layout(constant_id = SC_NEE) const bool sc_nee = false;
layout(constant_id = SC_GBUFFER) const bool sc_gbuffer = false;
layout(constant_id = SC_GRADIENTS) const bool sc_gradients = false;

layout(set = 0, binding = B_FRAME, std140) uniform Frame { FrameUniforms u; };
#include "camera.glsl"
layout(set = 0, binding = B_RADIANCE, rgba32f) uniform writeonly image2D radiance_out;
// >>split lighting: the indirect channel (FRAME_FLAG_SPLIT only; otherwise B_RADIANCE's image)
layout(set = 0, binding = B_RADIANCE_IND, rgba32f) uniform writeonly image2D radiance_ind_out;
layout(set = 0, binding = B_STATS, std430) buffer Stats { uint stats[]; };
// >>SVGF: the G-buffer's surface at this pixel: raster at the same
// (jittered) point, or (sc_gbuffer) written here from the primary hit
layout(set = 0, binding = B_GB_DEPTH, r32f) uniform writeonly image2D gb_depth;
layout(set = 0, binding = B_GB_NORMAL, rg16_snorm) uniform writeonly image2D gb_normal;
layout(set = 0, binding = B_GB_ID) uniform uimage2D gb_id; // r16ui or r32ui (gbuffer.h): demodulation reads it
layout(set = 0, binding = B_GB_GM, r16f) uniform writeonly image2D gb_gm; // the depth's gradient
// >>NEE: light sampling reads the emissive triangles in world space
layout(set = 0, binding = B_LIGHTS, std430) readonly buffer Lights { LightHeader light_header; LightTri lights[]; };
// >>temporal gradients (sc_gradients; grad.h): the stratum grid's samples
layout(set = 0, binding = B_GRAD_SAMPLES, r32ui) uniform readonly uimage2D grad_samples;
layout(set = 0, binding = B_GRAD_SRC, rgba32ui) uniform writeonly uimage2D grad_src;
layout(set = 0, binding = B_GRAD_SRC_PREV, rgba32ui) uniform readonly uimage2D grad_src_prev;
layout(set = 0, binding = B_GRAD_SEED, rg32ui) uniform writeonly uimage2D grad_seed;
layout(set = 0, binding = B_GRAD_SEED_PREV, rg32ui) uniform readonly uimage2D grad_seed_prev;
layout(set = 0, binding = B_GRAD, rg32f) uniform writeonly image2D grad_out;

HitPayload trace_closest(vec3 org, vec3 dir);
bool trace_occluded(vec3 org, vec3 dir, float tmax);

float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }

vec3 light_vertex(uint inst, uint v)
{
	return (inst_model(inst) * vec4(vert_position(v), 1.0)).xyz;
}

// >>NEE: one light sample from surface point x (normal ns, facing side nf),
// MIS-weighted (power heuristic) against the cosine-weighted BSDF sample.
// Returns Le * (albedo / pi) * cos_x / p_light * w_light, without throughput.
// Costs one shadow ray.
vec3 sample_light(vec3 x, vec3 ns, vec3 nf, vec3 albedo, inout uint rng, inout uint rays)
{
	uint n = light_header.count.x;
	float r0 = rng_next(rng), r1 = rng_next(rng), r2 = rng_next(rng);
	if (!(light_header.total.x > 0.0))
		return vec3(0.0); // >>keyframed emission: every light is off now
	// first triangle whose CDF exceeds r0
	uint lo = 0u, hi = n - 1u;
	while (lo < hi) {
		uint mid = (lo + hi) / 2u;
		if (lights[mid].cdf.x > r0)
			hi = mid;
		else
			lo = mid + 1u;
	}
	LightTri L = lights[lo];
	uint inst = L.info.x;
	uvec3 v = tri_indices(L.info.y) + L.info.z;
	vec3 p0 = light_vertex(inst, v.x);
	vec3 p1 = light_vertex(inst, v.y);
	vec3 p2 = light_vertex(inst, v.z);
	float su = sqrt(r1);
	vec3 y = p0 * (1.0 - su) + p1 * (su * (1.0 - r2)) + p2 * (su * r2);
	vec3 ny = normalize(cross(p1 - p0, p2 - p0));
	vec3 d = y - x;
	float d2 = dot(d, d);
	float dist = sqrt(d2);
	vec3 wi = d / dist;
	float cos_x = dot(ns, wi), cos_y = -dot(ny, wi);
	// one-sided emission; the light must lie above the geometric plane too
	vec3 le = material_at(L.info.w).emission.rgb;
	if (cos_x <= 0.0 || cos_y <= 0.0 || dot(nf, wi) <= 0.0 || d2 <= 0.0 || !(luminance(le) > 0.0))
		return vec3(0.0);
	float p_light = luminance(le) / light_header.total.x * d2 / cos_y; // solid angle
	float p_bsdf = cos_x * 0.31830988618;
	vec3 org = offset_ray(x, nf);
	bool occluded = trace_occluded(org, wi, dist * (1.0 - 1e-4));
	rays++;
	if (occluded)
		return vec3(0.0);
	float w = p_light * p_light / (p_light * p_light + p_bsdf * p_bsdf);
	return le * albedo * (0.31830988618 * cos_x / p_light * w);
}

// >>SVGF: what gbuffer.frag writes for this pixel, from the primary hit of
// the ray through its centre moved by the frame's jitter (the raster pass
// samples the same point through its jittered projection).
// Linear depth's screen gradient, fwidth = |dz/dx| + |dz/dy| there, comes
// from the hit's plane met by the next pixels' rays: exact for the
// triangle's plane, as the raster's interpolated depth is.
float plane_depth(uvec2 pix, uvec2 size, vec3 org, vec3 x, vec3 ng)
{
	vec3 d = camera_ray(vec2(pix) + 0.5 + frame_jitter(), vec2(size));
	float t = dot(x - org, ng) / dot(d, ng);
	return -(u.view * vec4(org + t * d, 1.0)).z;
}

void write_gbuffer(uvec2 pix, uvec2 size, vec3 org, vec3 dir, HitPayload hit)
{
	ivec2 q = ivec2(pix);
	if (hit.pos_t.w < 0.0) {
		// the raster pass's clear values: background
		imageStore(gb_depth, q, vec4(0.0));
		imageStore(gb_normal, q, vec4(0.0));
		imageStore(gb_id, q, uvec4(0u));
		imageStore(gb_gm, q, vec4(0.0));
		return;
	}
	uint id = floatBitsToUint(hit.ns.w);
	vec3 x = hit.pos_t.xyz, ng = hit.ng_mat.xyz;
	bool front = dot(dir, ng) < 0.0;
	vec3 nf = front ? ng : -ng;
	vec3 ns = dot(hit.ns.xyz, nf) < 0.0 ? reflect(hit.ns.xyz, nf) : hit.ns.xyz;
	float z = -(u.view * vec4(x, 1.0)).z;
	float zx = plane_depth(pix + uvec2(1u, 0u), size, org, x, ng);
	float zy = plane_depth(pix + uvec2(0u, 1u), size, org, x, ng);
	float grad = abs(zx - z) + abs(zy - z);
	if (isnan(grad) || isinf(grad) || zx <= 0.0 || zy <= 0.0)
		grad = z; // a neighbour's ray misses the plane: grazing, the raster's fwidth is large too
	imageStore(gb_depth, q, vec4(z));
	imageStore(gb_normal, q, vec4(oct_encode(ns), 0.0, 0.0));
	imageStore(gb_id, q, uvec4(gb_id_pack(id, front)));
	imageStore(gb_gm, q, grad_pack(grad));
}

// One path's state between bounces.
struct Path {
	vec3 org, dir;
	vec3 throughput, radiance, indirect;
	float prev_pdf; // >>NEE: BSDF pdf of the last diffuse scatter; 0 after the camera or a mirror
	uint rng;
};

// Emission of the front face the path's ray reached at depth, MIS-weighted
// against light sampling where NEE could have found it too.
// >>split lighting: direct = one scattering event at the primary hit (its
// NEE sample, depth 0, and the emission its ray finds, depth 1); indirect =
// the rest (emission at depth >= 2, NEE at depth >= 1).
void collect_emission(inout Path p, HitPayload hit, MaterialData m, uint depth, bool split)
{
	float w = 1.0;
	if (sc_nee && p.prev_pdf > 0.0 && light_header.total.x > 0.0) {
		// >>NEE: this emitter could also have been light-sampled
		float cos_y = -dot(p.dir, hit.ng_mat.xyz);
		float t = hit.pos_t.w;
		float pl = luminance(m.emission.rgb) / light_header.total.x * t * t / cos_y;
		w = p.prev_pdf * p.prev_pdf / (p.prev_pdf * p.prev_pdf + pl * pl);
	}
	vec3 le = p.throughput * m.emission.rgb * w;
	if (split && depth >= 2u)
		p.indirect += le;
	else
		p.radiance += le;
}

// The next segment from hit (light sample first with NEE); false when
// Russian roulette ends the path.
bool scatter(inout Path p, HitPayload hit, MaterialData m, bool front, uint depth, bool split, inout uint rays)
{
	// scatter on the side the ray came from; surfaces are two-sided
	vec3 ng = hit.ng_mat.xyz;
	vec3 nf = front ? ng : -ng;
	vec3 ns = hit.ns.xyz;
	ns = dot(ns, nf) < 0.0 ? reflect(ns, nf) : ns;
	vec3 x = hit.pos_t.xyz;
	if (sc_mirrors && m.info.x == MAT_MIRROR) {
		p.dir = reflect(p.dir, ns);
		p.prev_pdf = 0.0; // delta: BSDF sampling only
	} else {
		if (sc_nee) {
			vec3 ld = p.throughput * sample_light(x, ns, nf, m.albedo.rgb, p.rng, rays);
			if (split && depth >= 1u)
				p.indirect += ld;
			else
				p.radiance += ld;
		}
		// cosine-weighted hemisphere (Malley): pdf cos/pi cancels the BRDF's
		float r1 = rng_next(p.rng), r2 = rng_next(p.rng);
		float r = sqrt(r1), phi = 6.28318530718 * r2;
		vec3 t = abs(ns.x) > 0.5 ? vec3(0, 1, 0) : vec3(1, 0, 0);
		vec3 b1 = normalize(cross(t, ns));
		vec3 b2 = cross(ns, b1);
		p.dir = normalize(b1 * (r * cos(phi)) + b2 * (r * sin(phi)) + ns * sqrt(max(0.0, 1.0 - r1)));
		p.prev_pdf = sqrt(max(0.0, 1.0 - r1)) * 0.31830988618;
	}
	// a direction drawn about the shading normal can point into the
	// surface; mirror it back about the geometric plane rather than
	// lose the path (or push its origin through the surface)
	float below = dot(p.dir, nf);
	if (below <= 0.0)
		p.dir = normalize(p.dir - 2.0 * below * nf + nf * 1e-4);
	p.throughput *= m.albedo.rgb;
	if (sc_rr && depth >= uint(PT_RR_START)) {
		float q = min(max(p.throughput.r, max(p.throughput.g, p.throughput.b)), 0.95);
		if (rng_next(p.rng) >= q)
			return false;
		p.throughput /= q;
	}
	p.org = offset_ray(x, nf);
	return true;
}

// Sample s of pixel pix from RNG state rng: its radiance and (split)
// indirect part, zeroed if not finite (a NaN would poison every later
// frame's average), and its primary hit. given: the primary hit is
// `first`, seen along first_dir (temporal gradients: a surface sample of
// the last frame, or the camera ray's hit traced already), not traced here.
void trace_sample(uvec2 pix, uvec2 size, vec3 org0, vec3 dir0, uint s, uint rng, bool given, HitPayload first,
		  vec3 first_dir, bool split, inout uint rays, out vec3 radiance, out vec3 indirect,
		  out HitPayload primary)
{
	uint bounces = min(u.frame.w, uint(PT_MAX_BOUNCES));
	Path p;
	p.rng = rng;
	p.org = org0;
	p.dir = dir0;
	if ((u.size.z & FRAME_FLAG_JITTER_SAMPLE) != 0u) // >>pixel filter (raw): this sample's own point
		p.dir = normalize(camera_ray(vec2(pix) + 0.5 + filter_offset(vec2(rng_next(p.rng), rng_next(p.rng))), vec2(size)));
	p.throughput = vec3(1.0);
	p.radiance = vec3(0.0);
	p.indirect = vec3(0.0);
	p.prev_pdf = 0.0;
	primary = HitPayload(vec4(0.0, 0.0, 0.0, PT_MISS_T), vec4(0.0), vec4(0.0), vec4(0.0));
	for (uint depth = 0u; depth <= bounces; depth++) {
		HitPayload hit;
		if (given && depth == 0u) {
			hit = first;
			p.dir = first_dir;
		} else {
			hit = trace_closest(p.org, p.dir);
			rays++;
		}
		if (depth == 0u)
			primary = hit;
		if (sc_gbuffer && s == 0u && depth == 0u && !given)
			write_gbuffer(pix, size, p.org, p.dir, hit);
		if (hit.pos_t.w < 0.0)
			break; // black background
		MaterialData m = material_at(floatBitsToUint(hit.ng_mat.w));
		bool front = dot(p.dir, hit.ng_mat.xyz) < 0.0;
		if (sc_emissive && front)
			collect_emission(p, hit, m, depth, split);
		if (depth == bounces || !scatter(p, hit, m, front, depth, split, rays))
			break;
	}
	radiance = p.radiance;
	indirect = p.indirect;
	if (any(isnan(radiance)) || any(isinf(radiance)) || any(isnan(indirect)) || any(isinf(indirect))) {
		radiance = vec3(0.0);
		indirect = vec3(0.0);
	}
}

// >>temporal gradients: is pix where this frame re-shades a sample of the
// last (grad_project.comp chose it)? Then that sample's surface now, its
// seed and its luminance then.
bool gradient_sample(uvec2 pix, uvec2 size, out HitPayload first, out uint seed, out float lum_old)
{
	first = HitPayload(vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0));
	seed = 0u;
	lum_old = 0.0;
	uint key = imageLoad(grad_samples, ivec2(pix / GRAD_STRATUM)).x;
	if (key == 0u || (key & 15u) != grad_place(pix))
		return false;
	uint gw = grad_grid(size).x, qi = (key >> 4) - 1u;
	ivec2 q = ivec2(qi % gw, qi / gw);
	uvec4 src = imageLoad(grad_src_prev, q);
	uvec2 sd = imageLoad(grad_seed_prev, q).xy;
	uint inst = src.x - 1u;
	first = surface_at(inst, src.y, vec2(uintBitsToFloat(src.z), uintBitsToFloat(src.w)), 0.0,
			   mat4x3(inst_model(inst)));
	seed = sd.x;
	lum_old = uintBitsToFloat(sd.y);
	return true;
}

// Pixel pix of a size image: the frame's samples, demodulated for SVGF.
// >>temporal gradients: where gradient_sample() says so, sample 0 is the
// re-shaded one (A-SVGF: the gradient costs no extra path), and the
// stratum's chosen pixel keeps its sample 0 for the next frame.
void pt_shade_pixel(uvec2 pix, uvec2 size)
{
	// the pixel centre plus this frame's jitter (temporal/svgf): the
	// G-buffer's sample point, so demodulation divides by what the rays see
	vec3 dir0 = normalize(camera_ray(vec2(pix) + 0.5 + frame_jitter(), vec2(size)));
	vec3 org0 = u.camera_pos.xyz;
	uint spp = max(u.frame.z, 1u);
	// >>split lighting: sum holds the direct part plus the primary hit's own
	// emission, sum_ind the indirect part
	bool split = (u.size.z & FRAME_FLAG_SPLIT) != 0u;
	vec3 sum = vec3(0.0), sum_ind = vec3(0.0);
	uint rays = 0u;
	uint pixel_seed = pcg_hash(pix.x + pix.y * size.x + pcg_hash(u.frame.y));
	HitPayload first;
	uint seed0 = pcg_hash(pixel_seed ^ pcg_hash(u.frame.x * 65537u)), kept_seed;
	float lum_old, lum0 = 0.0;
	bool reshade = sc_gradients && gradient_sample(pix, size, first, kept_seed, lum_old);
	vec3 first_dir = dir0;
	if (reshade) {
		// the camera's ray to the kept surface point
		seed0 = kept_seed;
		vec3 d = first.pos_t.xyz - org0;
		first.pos_t.w = length(d);
		first_dir = d / first.pos_t.w;
	}
	// >>temporal gradients, traced G-buffer: every pixel traces its camera
	// ray here, re-shading or not, so no SIMD lane or warp waits on the
	// ninth that would otherwise trace one more for its G-buffer; sample 0
	// of the others starts from that hit
	bool given = reshade;
	if (sc_gradients && sc_gbuffer) {
		HitPayload cam = trace_closest(org0, dir0);
		rays++;
		write_gbuffer(pix, size, org0, dir0, cam);
		if (!reshade)
			first = cam;
		given = true;
	}
	HitPayload primary0;
	for (uint s = 0u; s < spp; s++) {
		vec3 radiance, indirect;
		HitPayload primary;
		uint rng = s == 0u ? seed0 : pcg_hash(pixel_seed ^ pcg_hash(u.frame.x * 65537u + s));
		trace_sample(pix, size, org0, dir0, s, rng, given && s == 0u, first, first_dir, split, rays, radiance,
			     indirect, primary);
		if (s == 0u) {
			primary0 = primary;
			lum0 = luminance(radiance + indirect);
		}
		sum += radiance;
		sum_ind += indirect;
	}
	if (sc_gradients) {
		uvec2 st = pix / GRAD_STRATUM;
		if (reshade)
			imageStore(grad_out, ivec2(st), vec4(lum0, lum_old, 0.0, 0.0));
		if (all(equal(pix, grad_source_pixel(st, u.frame.x, u.frame.y, size)))) {
			bool hit = primary0.pos_t.w >= 0.0;
			uvec4 src = uvec4(floatBitsToUint(primary0.ns.w) + 1u, floatBitsToUint(primary0.tri.x),
					  floatBitsToUint(primary0.tri.y), floatBitsToUint(primary0.tri.z));
			imageStore(grad_src, ivec2(st), hit ? src : uvec4(0u));
			imageStore(grad_seed, ivec2(st), uvec4(seed0, floatBitsToUint(lum0), 0u, 0u));
		}
	}
	vec3 result = sum / float(spp);
	if ((u.size.z & FRAME_FLAG_DEMODULATE) != 0u) {
		// >>SVGF: illumination only; svgf_remodulate.comp inverts this exactly:
		// both take albedo and emission from the G-buffer id's material (with
		// sc_gbuffer this invocation's own store: program order makes it visible)
		uint gid = imageLoad(gb_id, ivec2(pix)).x;
		MaterialData gm = material_at(gid == 0u ? 0u : inst_info(gb_id_instance(gid)).x);
		vec3 e = gb_emission_of(gm, gid);
		vec3 a = gb_albedo_of(gm, gid);
		result = (result - e) / a;
		if (split)
			imageStore(radiance_ind_out, ivec2(pix), vec4(sum_ind / float(spp) / a, 1.0));
	}
	imageStore(radiance_out, ivec2(pix), vec4(result, 1.0));
	if (sc_count_rays)
		atomicAdd(stats[0], rays);
}

#endif
