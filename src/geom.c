/* geom.c: geometry buffers (see geom.h). */
#include "geom.h"

#include "err.h"
#include "vkutil.h"

#include <cglm/cglm.h>
#include <string.h>

/* >>NEE: the emissive triangles (of every instance whose material emits at
 * some time) and their world areas at t = 0: animations are rigid, so the
 * areas hold at every time; the CDF's weights come later (lights_weigh). */
static int
lights_build(struct geom *g, arena *a, const struct scene *s)
{
	uint64_t n = 0;
	for (uint32_t i = 0; i < s->instance_count; i++)
		if (scene_material_emits(&s->materials[s->instances[i].material]))
			n += s->meshes[s->instances[i].mesh].triangle_count;
	if (n > (1u << 24))
		return err_fail(FAUST_EXIT_INPUT, "--nee: %llu emissive triangles (at most 2^24)", (unsigned long long)n);
	g->light_count = (uint32_t)n;
	g->light_tris = arena_push(a, struct LightTri, n ? n : 1);
	g->light_area = arena_push(a, float, n ? n : 1);
	uint32_t k = 0;
	for (uint32_t i = 0; i < s->instance_count; i++) {
		const struct scene_instance *in = &s->instances[i];
		if (!scene_material_emits(&s->materials[in->material]))
			continue;
		mat4 mm = GLM_MAT4_IDENTITY_INIT;
		scene_instance_matrix(in, 0.0, (float *)mm);
		const struct scene_mesh *me = &s->meshes[in->mesh];
		for (uint32_t t = 0; t < me->triangle_count; t++) {
			vec3 p[3];
			for (int c = 0; c < 3; c++) {
				const float *v = me->positions + 3 * me->indices[3 * t + (uint32_t)c];
				glm_mat4_mulv3(mm, (vec3){v[0], v[1], v[2]}, 1.0f, p[c]);
			}
			vec3 e1, e2, cr;
			glm_vec3_sub(p[1], p[0], e1);
			glm_vec3_sub(p[2], p[0], e2);
			glm_vec3_cross(e1, e2, cr);
			g->light_area[k] = 0.5f * glm_vec3_norm(cr);
			struct LightTri *L = &g->light_tris[k++];
			memset(L, 0, sizeof(*L));
			L->info[0] = i;
			L->info[1] = g->first_index[in->mesh] + 3 * t;
			L->info[2] = g->first_vertex[in->mesh];
			L->info[3] = in->material;
		}
	}
	return 0;
}

/* The light list at time t into out (LightHeader, then LightTri[]): the
 * CDF over area x luminance of each triangle's emission then. A light
 * switched off has zero weight: its entries repeat the CDF before them,
 * so the search (first CDF above r) never stops there; from the last
 * weighted entry on, every CDF is exactly 1 (r in [0, 1) always lands on
 * a weighted one). All dark: total 0, which the shader reads as no light. */
static void
lights_weigh(const struct geom *g, double t, uint8_t *out)
{
	const struct scene *s = g->scene;
	struct LightTri *tris = (struct LightTri *)(out + sizeof(struct LightHeader));
	double total = 0;
	uint32_t last = 0;
	for (uint32_t k = 0; k < g->light_count; k++) {
		float e[3];
		tris[k] = g->light_tris[k];
		scene_material_emission(&s->materials[tris[k].info[3]], t, e);
		double w = (0.2126 * e[0] + 0.7152 * e[1] + 0.0722 * e[2]) * g->light_area[k];
		tris[k].cdf[1] = (float)w;
		total += w;
		tris[k].cdf[0] = (float)total; /* normalised below */
		if (w > 0)
			last = k;
	}
	for (uint32_t k = 0; k < g->light_count && total > 0; k++) {
		tris[k].cdf[0] = k >= last ? 1.0f : (float)(tris[k].cdf[0] / total);
		tris[k].cdf[1] = (float)(tris[k].cdf[1] / total);
	}
	if (g->light_count == 0)
		memset(tris, 0, sizeof(struct LightTri));
	struct LightHeader lh;
	memset(&lh, 0, sizeof(lh));
	lh.count[0] = g->light_count;
	lh.total[0] = (float)total;
	memcpy(out, &lh, sizeof(lh));
}

/* Material table at time t into md. */
static void
materials_write(const struct scene *s, double t, struct MaterialData *md)
{
	for (uint32_t i = 0; i < s->material_count; i++) {
		memset(&md[i], 0, sizeof(md[i]));
		memcpy(md[i].albedo, s->materials[i].albedo, sizeof(float) * 3);
		scene_material_emission(&s->materials[i], t, md[i].emission);
		md[i].info[0] = s->materials[i].type;
	}
}

int
geom_plan(struct geom *g, struct gpumem *m, arena *a, const struct scene *s, bool nee)
{
	memset(g, 0, sizeof(*g));
	g->scene = s;
	g->first_vertex = arena_push(a, uint32_t, s->mesh_count);
	g->first_index = arena_push(a, uint32_t, s->mesh_count);
	for (uint32_t i = 0; i < s->mesh_count; i++) {
		g->first_vertex[i] = (uint32_t)g->vertex_count;
		g->first_index[i] = (uint32_t)g->index_count;
		g->vertex_count += s->meshes[i].vertex_count;
		g->index_count += 3ull * s->meshes[i].triangle_count;
	}
	if (g->index_count > UINT32_MAX || g->vertex_count > UINT32_MAX / 3)
		return err_fail(FAUST_EXIT_INPUT, "scene too large: %llu vertices, %llu indices",
				(unsigned long long)g->vertex_count, (unsigned long long)g->index_count);
	/* the driver's BLAS builds read them by address (pipeline tracer only);
	 * the compute tracer may read them as texel buffers (bvhaccel.h) */
	const VkBufferUsageFlags tx = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
	const VkBufferUsageFlags geo_use = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT | tx |
					   (m->g->has_rt ? VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT |
								   VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR
							 : 0);
	const VkMemoryPropertyFlags dl = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
	const VkMemoryPropertyFlags hv = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
	VkDeviceSize vbytes = g->vertex_count * 3 * sizeof(float);
	VkDeviceSize ibytes = g->index_count * sizeof(uint32_t);
	VkDeviceSize mbytes = (VkDeviceSize)s->material_count * sizeof(struct MaterialData);
	TRY(gpumem_buffer(m, "positions", GPUMEM_PASS_GEOMETRY, vbytes, geo_use, 0, dl, &g->positions));
	TRY(gpumem_buffer(m, "normals", GPUMEM_PASS_GEOMETRY, vbytes, geo_use, 0, dl, &g->normals));
	TRY(gpumem_buffer(m, "indices", GPUMEM_PASS_GEOMETRY, ibytes, geo_use, 0, dl, &g->indices));
	struct scene_features feat;
	scene_features_of(s, &feat);
	g->emission_keyed = feat.emission_keyed;
	for (uint32_t k = 0; k < (g->emission_keyed ? FRAME_LAG : 1); k++) {
		char name[GPUMEM_NAME_MAX];
		snprintf(name, sizeof(name), g->emission_keyed ? "materials [%u]" : "materials", k);
		TRY(gpumem_buffer(m, name, GPUMEM_PASS_GEOMETRY, mbytes,
				  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT | tx,
				  g->emission_keyed ? hv : 0, g->emission_keyed ? 0 : dl, &g->materials[k]));
		g->materials[FRAME_LAG - 1] = g->materials[k];
	}
	TRY(gpumem_buffer(m, "geometry staging", GPUMEM_PASS_UNIFORM, 2 * vbytes + ibytes + mbytes,
			  VK_BUFFER_USAGE_TRANSFER_SRC_BIT, hv, 0, &g->staging));
	/* uploads end before the first frame: its memory serves the frames' images */
	gpumem_use(m, g->staging, GPUMEM_AT_GEOMETRY, GPUMEM_AT_GEOMETRY, false);
	/* >>NEE */
	if (nee)
		TRY(lights_build(g, a, s));
	VkDeviceSize lbytes = sizeof(struct LightHeader) + sizeof(struct LightTri) * (g->light_count ? g->light_count : 1);
	for (uint32_t k = 0; k < (g->emission_keyed ? FRAME_LAG : 1); k++) {
		char name[GPUMEM_NAME_MAX];
		snprintf(name, sizeof(name), g->emission_keyed ? "emissive triangles [%u]" : "emissive triangles", k);
		TRY(gpumem_buffer(m, name, GPUMEM_PASS_GEOMETRY, lbytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, hv, 0,
				  &g->lights[k]));
		g->lights[FRAME_LAG - 1] = g->lights[k];
	}
	for (uint32_t f = 0; f < FRAME_LAG; f++) {
		char name[GPUMEM_NAME_MAX];
		snprintf(name, sizeof(name), "instance data [%u]", f);
		TRY(gpumem_buffer(m, name, GPUMEM_PASS_UNIFORM,
				  (VkDeviceSize)s->instance_count * sizeof(struct InstanceData),
				  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | tx, hv, 0, &g->instances[f]));
	}
	return 0;
}

void
geom_upload(struct geom *g, struct gpumem *m, VkCommandBuffer cmd)
{
	const struct scene *s = g->scene;
	uint8_t *st = gpumem_get(m, g->staging)->map;
	VkDeviceSize vbytes = g->vertex_count * 3 * sizeof(float);
	VkDeviceSize ibytes = g->index_count * sizeof(uint32_t);
	for (uint32_t i = 0; i < s->mesh_count; i++) {
		const struct scene_mesh *me = &s->meshes[i];
		size_t vb = (size_t)me->vertex_count * 3 * sizeof(float);
		memcpy(st + (size_t)g->first_vertex[i] * 12, me->positions, vb);
		memcpy(st + vbytes + (size_t)g->first_vertex[i] * 12, me->normals, vb);
		memcpy(st + 2 * vbytes + (size_t)g->first_index[i] * 4, me->indices,
		       (size_t)me->triangle_count * 3 * sizeof(uint32_t));
	}
	materials_write(s, 0.0, (struct MaterialData *)(st + 2 * vbytes + ibytes));
	/* >>NEE: the light list (host-visible; keyed emission rewrites it per frame) */
	lights_weigh(g, 0.0, gpumem_get(m, g->lights[0])->map);
	VkBuffer src = gpumem_get(m, g->staging)->buffer;
	VkBufferCopy c = {0, 0, vbytes};
	vkCmdCopyBuffer(cmd, src, gpumem_get(m, g->positions)->buffer, 1, &c);
	c.srcOffset = vbytes;
	vkCmdCopyBuffer(cmd, src, gpumem_get(m, g->normals)->buffer, 1, &c);
	c.srcOffset = 2 * vbytes;
	c.size = ibytes;
	vkCmdCopyBuffer(cmd, src, gpumem_get(m, g->indices)->buffer, 1, &c);
	c.srcOffset = 2 * vbytes + ibytes;
	c.size = (VkDeviceSize)s->material_count * sizeof(struct MaterialData);
	if (!g->emission_keyed) /* else geom_write_emission writes each slot's */
		vkCmdCopyBuffer(cmd, src, gpumem_get(m, g->materials[0])->buffer, 1, &c);
	bool rt = m->g->has_rt; /* the BLAS builds read these too */
	vkutil_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
		       m->g->trace_stages | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT |
			       (rt ? VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR : 0),
		       VK_ACCESS_SHADER_READ_BIT | (rt ? VK_ACCESS_ACCELERATION_STRUCTURE_READ_BIT_KHR : 0));
}

bool
geom_write_instances(struct geom *g, struct gpumem *m, uint32_t slot, double t, double prev_t)
{
	const struct scene *s = g->scene;
	struct InstanceData *d = gpumem_get(m, g->instances[slot])->map;
	bool moved = false;
	for (uint32_t i = 0; i < s->instance_count; i++) {
		const struct scene_instance *in = &s->instances[i];
		scene_instance_matrix(in, t, d[i].model);
		mat4 mm, inv, prev, to_prev;
		float pm[16];
		scene_instance_matrix(in, prev_t, pm);
		memcpy(prev, pm, sizeof(prev));
		memcpy(mm, d[i].model, sizeof(mm));
		glm_mat4_inv(mm, inv);
		/* the motion's per-pixel inverse done once here; a still
		 * instance's is the identity exactly (its pixels move by 0) */
		bool still = true;
		for (int c = 0; c < 4; c++)
			still = still && glm_vec4_eqv(prev[c], mm[c]);
		if (still) {
			glm_mat4_identity(to_prev);
		} else {
			glm_mat4_mul(prev, inv, to_prev);
			moved = true;
		}
		memcpy(d[i].to_prev, to_prev, sizeof(to_prev));
		glm_mat4_transpose(inv);
		memcpy(d[i].normal_model, inv, sizeof(inv));
		d[i].info[0] = in->material;
		d[i].info[1] = g->first_index[in->mesh];
		d[i].info[2] = g->first_vertex[in->mesh];
		d[i].info[3] = i;
	}
	return moved;
}

void
geom_write_emission(struct geom *g, struct gpumem *m, uint32_t slot, double t)
{
	if (!g->emission_keyed)
		return;
	materials_write(g->scene, t, gpumem_get(m, g->materials[slot])->map);
	lights_weigh(g, t, gpumem_get(m, g->lights[slot])->map);
}
