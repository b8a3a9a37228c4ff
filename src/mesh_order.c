/* mesh_order.c: Morton order of triangles, first-use order of vertices
 * (see mesh_order.h). */
#include "mesh_order.h"

#include "err.h"

#include <math.h>
#include <string.h>

uint32_t
mesh_order_spread10(uint32_t x)
{
	x &= 0x3FFu;
	x = (x | (x << 16)) & 0x030000FFu;
	x = (x | (x << 8)) & 0x0300F00Fu;
	x = (x | (x << 4)) & 0x030C30C3u;
	x = (x | (x << 2)) & 0x09249249u;
	return x;
}

int
mesh_order_morton(arena *a, struct scene_mesh *m)
{
	uint32_t nt = m->triangle_count, nv = m->vertex_count;
	if (nt == 0)
		return 0;
	arena_temp tmp = arena_temp_begin(a);
	uint32_t *key = arena_try_push(a, sizeof(uint32_t), nt, 16);
	uint32_t *key2 = arena_try_push(a, sizeof(uint32_t), nt, 16);
	uint32_t *ord = arena_try_push(a, sizeof(uint32_t), nt, 16);
	uint32_t *ord2 = arena_try_push(a, sizeof(uint32_t), nt, 16);
	uint32_t *idx = arena_try_push(a, sizeof(uint32_t), 3u * (size_t)nt, 16);
	uint32_t *remap = arena_try_push(a, sizeof(uint32_t), nv, 16);
	float *attr = arena_try_push(a, sizeof(float), 3u * (size_t)nv, 16);
	if (!key || !key2 || !ord || !ord2 || !idx || !remap || !attr) {
		arena_temp_end(tmp);
		return err_fail(FAUST_EXIT_MEMORY,
				"mesh '%s': no arena room to reorder %u triangles; raise --arena-mib",
				m->name, nt);
	}
	/* centroid bounds, so the 1024 cells per axis span the mesh */
	float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
	for (uint32_t t = 0; t < nt; t++)
		for (uint32_t k = 0; k < 3; k++) {
			const uint32_t *tri = &m->indices[t * 3u];
			float c = (m->positions[tri[0] * 3u + k] + m->positions[tri[1] * 3u + k] +
				   m->positions[tri[2] * 3u + k]) / 3.0f;
			lo[k] = fminf(lo[k], c);
			hi[k] = fmaxf(hi[k], c);
		}
	for (uint32_t t = 0; t < nt; t++) {
		const uint32_t *tri = &m->indices[t * 3u];
		uint32_t code = 0;
		for (uint32_t k = 0; k < 3; k++) {
			float c = (m->positions[tri[0] * 3u + k] + m->positions[tri[1] * 3u + k] +
				   m->positions[tri[2] * 3u + k]) / 3.0f;
			float ext = hi[k] - lo[k];
			float f = ext > 0 ? (c - lo[k]) / ext : 0.0f;
			/* positions are finite (mesh_finish), still clamp: f may be NaN
			 * only if ext overflowed to inf */
			uint32_t q = f > 0 ? (f >= 1 ? 1023u : (uint32_t)(f * 1023.0f)) : 0u;
			code |= mesh_order_spread10(q) << (2 - k);
		}
		key[t] = code;
		ord[t] = t;
	}
	/* LSD radix sort, stable, 10 bits a pass */
	uint32_t count[1024];
	for (uint32_t shift = 0; shift < 30; shift += 10) {
		memset(count, 0, sizeof(count));
		for (uint32_t t = 0; t < nt; t++)
			count[(key[t] >> shift) & 1023u]++;
		uint32_t sum = 0;
		for (uint32_t b = 0; b < 1024; b++) {
			uint32_t c = count[b];
			count[b] = sum;
			sum += c;
		}
		for (uint32_t t = 0; t < nt; t++) {
			uint32_t d = count[(key[t] >> shift) & 1023u]++;
			key2[d] = key[t];
			ord2[d] = ord[t];
		}
		uint32_t *x = key;
		key = key2;
		key2 = x;
		x = ord;
		ord = ord2;
		ord2 = x;
	}
	/* vertices in the order the sorted triangles first use them */
	memset(remap, 0xFF, sizeof(uint32_t) * nv);
	uint32_t used = 0;
	for (uint32_t t = 0; t < nt; t++)
		for (uint32_t j = 0; j < 3; j++) {
			uint32_t v = m->indices[ord[t] * 3u + j];
			if (remap[v] == UINT32_MAX)
				remap[v] = used++;
			idx[t * 3u + j] = remap[v];
		}
	memcpy(m->indices, idx, sizeof(uint32_t) * 3u * nt);
	float *arrays[2] = {m->positions, m->normals};
	for (int i = 0; i < 2; i++) {
		if (!arrays[i])
			continue;
		for (uint32_t v = 0; v < nv; v++)
			if (remap[v] != UINT32_MAX)
				memcpy(&attr[remap[v] * 3u], &arrays[i][v * 3u], sizeof(float) * 3);
		memcpy(arrays[i], attr, sizeof(float) * 3u * used);
	}
	m->vertex_count = used;
	arena_temp_end(tmp);
	return 0;
}
