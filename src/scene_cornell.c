/* scene_cornell.c: the built-in Cornell box (scenes/cornell.scene matches it).
 *
 * Room [-1,1] x [0,2] x [-1,1], open towards +z where the camera stands.
 * Light: a 0.5 x 0.4 quad just under the ceiling, emission (17, 12, 4) as in
 * the classic scene. A mirror sphere (radius 0.33) and a diffuse box.
 */
#include "mesh_order.h"
#include "meshgen.h"
#include "scene.h"

#include <cglm/cglm.h>
#include <string.h>

enum { MESH_QUAD, MESH_BOX, MESH_SPHERE, MESH_COUNT };
enum { MAT_WHITE, MAT_RED, MAT_GREEN, MAT_LIGHT, MAT_MIRROR, MAT_COUNT };

static void
material(struct scene_material *m, const char *name, uint32_t type, float r, float g, float b)
{
	memset(m, 0, sizeof(*m));
	strncpy(m->name, name, sizeof(m->name) - 1);
	m->type = type;
	m->albedo[0] = r;
	m->albedo[1] = g;
	m->albedo[2] = b;
}

/* translate * rotate(deg about axis) * scale */
static void
trs(float out[16], vec3 t, float deg, vec3 axis, vec3 s)
{
	mat4 m;
	glm_mat4_identity(m);
	glm_translate(m, t);
	if (deg != 0)
		glm_rotate(m, glm_rad(deg), axis);
	glm_scale(m, s);
	memcpy(out, m, sizeof(mat4));
}

static void
instance(struct scene_instance *in, const char *name, uint32_t mesh, uint32_t mat, vec3 t,
	 float deg, vec3 axis, vec3 s)
{
	memset(in, 0, sizeof(*in));
	strncpy(in->name, name, sizeof(in->name) - 1);
	in->mesh = mesh;
	in->material = mat;
	trs(in->transform, t, deg, axis, s);
}

void
scene_builtin_cornell(arena *a, struct scene *s)
{
	memset(s, 0, sizeof(*s));
	strncpy(s->name, "cornell (built-in)", sizeof(s->name) - 1);
	s->time_step = 1.0 / 30.0;

	s->meshes = arena_push(a, struct scene_mesh, MESH_COUNT);
	s->mesh_count = MESH_COUNT;
	meshgen_quad(a, &s->meshes[MESH_QUAD]);
	meshgen_box(a, &s->meshes[MESH_BOX]);
	meshgen_sphere(a, &s->meshes[MESH_SPHERE], 2);
	/* lavapipe's BVH builder keeps triangles in the order given */
	for (uint32_t i = 0; i < MESH_COUNT; i++)
		(void)mesh_order_sah(a, &s->meshes[i]);

	s->materials = arena_push(a, struct scene_material, MAT_COUNT);
	s->material_count = MAT_COUNT;
	material(&s->materials[MAT_WHITE], "white", SCENE_MAT_DIFFUSE, 0.73f, 0.73f, 0.73f);
	material(&s->materials[MAT_RED], "red", SCENE_MAT_DIFFUSE, 0.63f, 0.065f, 0.05f);
	material(&s->materials[MAT_GREEN], "green", SCENE_MAT_DIFFUSE, 0.14f, 0.45f, 0.091f);
	material(&s->materials[MAT_LIGHT], "light", SCENE_MAT_DIFFUSE, 0.78f, 0.78f, 0.78f);
	float *e = s->materials[MAT_LIGHT].emission;
	e[0] = 17.0f;
	e[1] = 12.0f;
	e[2] = 4.0f;
	material(&s->materials[MAT_MIRROR], "mirror", SCENE_MAT_MIRROR, 0.95f, 0.95f, 0.95f);

	enum { N = 8 };
	s->instances = arena_push(a, struct scene_instance, N);
	s->instance_count = N;
	struct scene_instance *in = s->instances;
	vec3 x = {1, 0, 0}, y = {0, 1, 0}, z = {0, 0, 1};
	/* the quad faces +Y; walls are quads turned to face into the room */
	instance(in++, "floor", MESH_QUAD, MAT_WHITE, (vec3){0, 0, 0}, 0, x, (vec3){2, 1, 2});
	instance(in++, "ceiling", MESH_QUAD, MAT_WHITE, (vec3){0, 2, 0}, 180, x, (vec3){2, 1, 2});
	instance(in++, "back", MESH_QUAD, MAT_WHITE, (vec3){0, 1, -1}, 90, x, (vec3){2, 1, 2});
	instance(in++, "left", MESH_QUAD, MAT_RED, (vec3){-1, 1, 0}, -90, z, (vec3){2, 1, 2});
	instance(in++, "right", MESH_QUAD, MAT_GREEN, (vec3){1, 1, 0}, 90, z, (vec3){2, 1, 2});
	instance(in++, "light", MESH_QUAD, MAT_LIGHT, (vec3){0, 1.99f, 0}, 180, x,
		 (vec3){0.5f, 1, 0.4f});
	instance(in++, "sphere", MESH_SPHERE, MAT_MIRROR, (vec3){-0.42f, 0.33f, -0.25f}, 0, y,
		 (vec3){0.33f, 0.33f, 0.33f});
	instance(in++, "box", MESH_BOX, MAT_WHITE, (vec3){0.38f, 0.6f, -0.3f}, -18, y,
		 (vec3){0.55f, 1.2f, 0.55f});

	struct scene_camera *c = &s->camera;
	memset(c, 0, sizeof(*c));
	c->position[1] = 1.0f;
	c->position[2] = 3.9f;
	c->target[1] = 1.0f;
	c->up[1] = 1.0f;
	c->fov_y_deg = 37.0f;
}

void
scene_builtin_closed_sphere(arena *a, struct scene *s, float rho, float le)
{
	memset(s, 0, sizeof(*s));
	strncpy(s->name, "closed sphere (built-in)", sizeof(s->name) - 1);
	s->time_step = 1.0 / 30.0;
	s->meshes = arena_push(a, struct scene_mesh, 1);
	s->mesh_count = 1;
	meshgen_sphere(a, &s->meshes[0], 2);
	/* reversed winding: the inside is the front (emission is one-sided) */
	struct scene_mesh *me = &s->meshes[0];
	for (uint32_t t = 0; t < me->triangle_count; t++) {
		uint32_t k = me->indices[t * 3 + 1];
		me->indices[t * 3 + 1] = me->indices[t * 3 + 2];
		me->indices[t * 3 + 2] = k;
	}
	s->materials = arena_push(a, struct scene_material, 1);
	s->material_count = 1;
	material(&s->materials[0], "furnace", SCENE_MAT_DIFFUSE, rho, rho, rho);
	for (int c = 0; c < 3; c++)
		s->materials[0].emission[c] = le;
	s->instances = arena_push(a, struct scene_instance, 1);
	s->instance_count = 1;
	instance(&s->instances[0], "sphere", 0, 0, (vec3){0, 0, 0}, 0, (vec3){0, 1, 0}, (vec3){5, 5, 5});
	s->camera.target[2] = -1;
	s->camera.up[1] = 1;
	s->camera.fov_y_deg = 60;
}
