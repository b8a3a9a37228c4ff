// pt_compute.glsl: the path tracer as a compute shader over faust's own BVH
// (bvh.h): pt_shade.glsl's shading with a software traversal, for devices
// without ray tracing pipelines and where it is faster (lavapipe). One
// invocation a pixel, 16x16 groups. Two builds: pt_compute.comp reads the
// BVH and the shading's data as uniform texel buffers (PT_TEXELS),
// pt_compute_storage.comp as storage buffers, for devices whose
// maxTexelBufferElements or texel formats the scene does not fit
// (bvhaccel.h chooses).
// Traversal: the top level over the moving instances' boxes and the static
// world tree, then that tree (world space) or the instance's mesh tree with
// the ray in object space (the inverse model matrix: t keeps its meaning);
// both children's boxes come with their parent, the nearer child
// is visited first and the farther one stacked. Triangles: Moeller-Trumbore
// with PT_TRI_EPS of barycentric slack. Shadow rays stop at the first hit.
#ifndef PT_COMPUTE_GLSL
#define PT_COMPUTE_GLSL

#include "shared.h"
#include "pt_shade.glsl"

layout(local_size_x = PT_WORKGROUP_X, local_size_y = PT_WORKGROUP_Y) in;
layout(constant_id = SC_STACK) const uint sc_stack = 80u;
layout(constant_id = SC_WORLD_ROOT) const uint sc_world_root = ~0u;

#ifdef PT_TEXELS
// uvec4 texels: lavapipe fetches a texel with one load a lane, where a
// storage buffer costs a bounds-checked load per lane and word
layout(set = 0, binding = B_BVH_NODES) uniform utextureBuffer node_texels;
layout(set = 0, binding = B_BVH_TRIS) uniform utextureBuffer tri_texels;

BvhNode node_at(uint i)
{
	int k = int(4u * i);
	return BvhNode(uintBitsToFloat(texelFetch(node_texels, k)), uintBitsToFloat(texelFetch(node_texels, k + 1)),
		       uintBitsToFloat(texelFetch(node_texels, k + 2)), uintBitsToFloat(texelFetch(node_texels, k + 3)));
}

BvhTri tri_at(uint i)
{
	int k = int(3u * i);
	return BvhTri(uintBitsToFloat(texelFetch(tri_texels, k)), uintBitsToFloat(texelFetch(tri_texels, k + 1)),
		      uintBitsToFloat(texelFetch(tri_texels, k + 2)));
}
#else
layout(set = 0, binding = B_BVH_NODES, std430) readonly buffer Nodes { BvhNode bvh_nodes[]; };
layout(set = 0, binding = B_BVH_TRIS, std430) readonly buffer Tris { BvhTri bvh_tris[]; };

BvhNode node_at(uint i) { return bvh_nodes[i]; }
BvhTri tri_at(uint i) { return bvh_tris[i]; }
#endif
// the tile this launch covers (renderer.c splits heavy frames) and the top
// level's root; the resolve pass's ResolvePush holds bytes 0-15
layout(push_constant) uniform Push { layout(offset = 16) TracePush pc; };

const float FAR = 3.0e38; // a box distance that means "missed": above any tmax

struct Hit {
	float t;    // closest so far (the ray's tmax)
	uint inst;  // ~0u: nothing yet
	uint prim;
	vec2 uv;
};

// 1/d without infinities, sign kept: 0 * inf would make NaN slabs
vec3 safe_inv(vec3 d)
{
	vec3 s = mix(vec3(1.0), vec3(-1.0), lessThan(d, vec3(0.0)));
	return s / max(abs(d), vec3(1e-30));
}

// Distance to the box along the ray where it enters within [0, tmax], else FAR.
float box_near(vec3 lo, vec3 hi, vec3 o, vec3 inv, float tmax)
{
	vec3 a = (lo - o) * inv, b = (hi - o) * inv;
	vec3 n = min(a, b), f = max(a, b);
	float tn = max(max(n.x, n.y), max(n.z, 0.0));
	float tf = min(min(f.x, f.y), min(f.z, tmax));
	return tn <= tf ? tn : FAR;
}

// Triangles [first, first + count) of instance inst; true if any_hit and one was hit.
bool leaf_test(uint first, uint count, uint inst, vec3 o, vec3 d, bool any_hit, inout Hit h)
{
	for (uint i = first; i < first + count; i++) {
		BvhTri tr = tri_at(i);
		vec3 pv = cross(d, tr.e2.xyz);
		float inv_det = 1.0 / dot(tr.e1.xyz, pv);
		vec3 tv = o - tr.v0.xyz;
		float bu = dot(tv, pv) * inv_det;
		vec3 qv = cross(tv, tr.e1.xyz);
		float bv = dot(d, qv) * inv_det;
		float t = dot(tr.e2.xyz, qv) * inv_det;
		// a zero determinant gives inf/NaN: every comparison below fails
		if (bu >= -PT_TRI_EPS && bv >= -PT_TRI_EPS && bu + bv <= 1.0 + PT_TRI_EPS && t > 0.0 && t < h.t) {
			uint ti = floatBitsToUint(tr.e1.w); // the world tree names each triangle's instance
			h.t = t;
			h.inst = ti == ~0u ? inst : ti;
			h.prim = floatBitsToUint(tr.v0.w);
			h.uv = vec2(bu, bv);
			if (any_hit)
				return true;
		}
	}
	return false;
}

// Instance inst's mesh tree from node root, the ray in object space.
bool blas_trace(uint root, uint inst, vec3 o, vec3 d, bool any_hit, inout Hit h)
{
	vec3 inv = safe_inv(d);
	// each step visits one node or tests one leaf: lavapipe runs every
	// branch some lane takes, so a step with two leaf tests costs both for
	// all 8 lanes; stack entries are a child and its count (0: a node).
	// The last entry pushed stays in top (~0u: none), out of the array:
	// llvmpipe's array stores and loads go lane by lane, and most pushes
	// are popped before the next (1% fewer instructions on the box)
	uint stack[sc_stack];
	uint sp = 0u, cur = root, count = 0u, top = ~0u;
	for (;;) {
		if (count != 0u) {
			if (leaf_test(cur, count, inst, o, d, any_hit, h))
				return true;
		} else {
			BvhNode n = node_at(cur);
			float tl = box_near(n.lo_l.xyz, n.hi_l.xyz, o, inv, h.t);
			float tr = box_near(n.lo_r.xyz, n.hi_r.xyz, o, inv, h.t);
			uint cl = floatBitsToUint(n.lo_l.w), kl = floatBitsToUint(n.hi_l.w);
			uint cr = floatBitsToUint(n.lo_r.w), kr = floatBitsToUint(n.hi_r.w);
			if (tr < tl) { // nearer child first
				float tt = tl; tl = tr; tr = tt;
				uint c = cl; cl = cr; cr = c;
				uint k = kl; kl = kr; kr = k;
			}
			if (tl < FAR) {
				if (tr < FAR) {
					if (top != ~0u)
						stack[sp++] = top;
					top = cr | kr << BVH_STACK_COUNT_SHIFT;
				}
				cur = cl;
				count = kl;
				continue;
			}
			if (tr < FAR) {
				cur = cr;
				count = kr;
				continue;
			}
		}
		uint e = top;
		top = ~0u;
		if (e == ~0u) {
			if (sp == 0u)
				return false;
			e = stack[--sp];
		}
		cur = e & ((1u << BVH_STACK_COUNT_SHIFT) - 1u);
		count = e >> BVH_STACK_COUNT_SHIFT;
	}
}

// Enters instance inst (mesh tree at root): the ray into object space; the
// world tree (inst ~0u) is in world space already.
bool instance_trace(uint inst, uint root, vec3 o, vec3 d, bool any_hit, inout Hit h)
{
	if (inst == ~0u)
		return blas_trace(root, inst, o, d, any_hit, h);
	mat3x4 w2o = inst_to_object(inst);
	vec3 oo = vec4(o, 1.0) * w2o, od = vec4(d, 0.0) * w2o;
	return blas_trace(root, inst, oo, od, any_hit, h);
}

// The top level: a leaf is an instance, its count its mesh's root + 1.
void top_trace(vec3 o, vec3 d, bool any_hit, inout Hit h)
{
	vec3 inv = safe_inv(d);
	uint stack[sc_stack];
	uint sp = 0u, node = 0u;
	for (;;) {
		BvhNode n = node_at(pc.top.x + node);
		float tl = box_near(n.lo_l.xyz, n.hi_l.xyz, o, inv, h.t);
		float tr = box_near(n.lo_r.xyz, n.hi_r.xyz, o, inv, h.t);
		uint cl = floatBitsToUint(n.lo_l.w), kl = floatBitsToUint(n.hi_l.w);
		uint cr = floatBitsToUint(n.lo_r.w), kr = floatBitsToUint(n.hi_r.w);
		if (tr < tl) {
			float tt = tl; tl = tr; tr = tt;
			uint c = cl; cl = cr; cr = c;
			uint k = kl; kl = kr; kr = k;
		}
		if (tl < FAR && kl != 0u) {
			if (instance_trace(cl, kl - 1u, o, d, any_hit, h))
				return;
			tl = FAR;
		}
		if (tr < h.t && kr != 0u) {
			if (instance_trace(cr, kr - 1u, o, d, any_hit, h))
				return;
			tr = FAR;
		}
		if (tr >= h.t)
			tr = FAR;
		if (tl < FAR) {
			if (tr < FAR)
				stack[sp++] = cr;
			node = cl;
		} else if (tr < FAR) {
			node = cr;
		} else if (sp > 0u) {
			node = stack[--sp];
		} else {
			return;
		}
	}
}

HitPayload trace_closest(vec3 org, vec3 dir)
{
	Hit h = Hit(1e38, ~0u, 0u, vec2(0.0));
	if (sc_world_root != ~0u)
		blas_trace(sc_world_root, ~0u, org, dir, false, h);
	else
		top_trace(org, dir, false, h);
	if (h.inst == ~0u)
		return HitPayload(vec4(0.0, 0.0, 0.0, PT_MISS_T), vec4(0.0), vec4(0.0), vec4(0.0));
	return surface_at(h.inst, h.prim, h.uv, h.t, mat4x3(inst_model(h.inst)));
}

bool trace_occluded(vec3 org, vec3 dir, float tmax)
{
	Hit h = Hit(tmax, ~0u, 0u, vec2(0.0));
	if (sc_world_root != ~0u)
		blas_trace(sc_world_root, ~0u, org, dir, true, h);
	else
		top_trace(org, dir, true, h);
	return h.inst != ~0u;
}

void main()
{
	uvec2 id = gl_GlobalInvocationID.xy;
	if (id.x < pc.tile.z && id.y < pc.tile.w)
		pt_shade_pixel(id + pc.tile.xy, u.size.xy);
}

#endif
