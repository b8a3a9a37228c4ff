/* scene.h: what the renderer draws, as loaded from a scene file or built in.
 *
 * A scene is materials, meshes (triangles in world-independent object space),
 * instances (mesh + material + base transform + animation) and a camera.
 * Everything lives in the permanent arena; nothing here touches Vulkan.
 * Time is a double in seconds; headless rendering uses frame * time_step.
 *
 * Matrices are column-major float[16] (GLSL's layout), m[col*4 + row].
 * Where each function is: scene_load and scene_parse in scene_parse.c, the
 * built-in scenes in scene_cornell.c, scene_open and scene_features_of in
 * scene.c, motion and its checks (scene_instance_matrix, scene_material_emission,
 * scene_material_emits, scene_camera_at,
 * scene_camera_up, scene_check_motion, scene_check_fov) in scene_anim.c.
 */
#ifndef FAUST_SCENE_H
#define FAUST_SCENE_H

#include "arena.h"

#include <stdbool.h>
#include <stdint.h>

#define SCENE_NAME_MAX 32

enum scene_material_type {
	SCENE_MAT_DIFFUSE = 0, /* Lambertian, albedo */
	SCENE_MAT_MIRROR = 1,  /* ideal specular reflector, albedo tints it */
};

struct scene_material {
	char name[SCENE_NAME_MAX];
	uint32_t type; /* enum scene_material_type */
	float albedo[3];
	float emission[3]; /* radiance emitted (W sr^-1 m^-2, linear RGB); any type */
	/* >>keyframed emission (`emit` lines): when emit_key_count > 0 the keys
	 * replace `emission` (scene_material_emission) */
	uint32_t emit_key_count;
	float *emit_times;   /* emit_key_count, strictly increasing */
	float *emit_values;  /* 3 per key: the emission at that time */
	uint8_t *emit_step;  /* per key: 1 = the value jumps at its time (held from the key before) */
};

struct scene_mesh {
	char name[SCENE_NAME_MAX];
	uint32_t vertex_count;
	uint32_t triangle_count;
	float *positions;  /* 3 per vertex */
	float *normals;    /* 3 per vertex, unit length; never NaN */
	uint32_t *indices; /* 3 per triangle, each < vertex_count, no degenerate triangles */
	float bounds_min[3];
	float bounds_max[3];
};

enum scene_anim_kind {
	SCENE_ANIM_NONE = 0,
	SCENE_ANIM_SPIN,  /* rotate about axis through the object's origin: angle = phase + speed*t */
	SCENE_ANIM_ORBIT, /* rotate about axis through center: angle = phase + speed*t */
	SCENE_ANIM_PATH,  /* keyframed translation, linear between keys, clamped at the ends */
};

struct scene_anim {
	uint32_t kind; /* enum scene_anim_kind */
	float axis[3]; /* unit */
	float center[3];
	float speed;   /* radians per second */
	float phase;   /* radians */
	uint32_t key_count;
	float *key_times;  /* key_count, strictly increasing */
	float *key_pos;    /* 3 per key: translation added to the base transform */
	uint8_t *key_step; /* NULL or per key: 1 = the translation jumps at its time (held from the key before) */
};

struct scene_instance {
	char name[SCENE_NAME_MAX];
	uint32_t mesh;
	uint32_t material;
	float transform[16]; /* base object-to-world */
	struct scene_anim anim;
};

struct scene_camera {
	float position[3];
	float target[3];
	float up[3];
	float fov_y_deg;
	struct scene_anim anim; /* moves position and target together */
};

struct scene {
	char name[64];
	struct scene_camera camera;
	struct scene_material *materials;
	uint32_t material_count;
	struct scene_mesh *meshes;
	uint32_t mesh_count;
	struct scene_instance *instances;
	uint32_t instance_count;
	double time_step; /* seconds per frame in headless rendering (default 1/30) */
};

/* What the scene calls for: pipelines are specialized on this, and per-frame
 * work nobody needs is skipped (see pt.c, renderer.c). */
struct scene_features {
	bool mirrors;          /* some instance's material is a mirror */
	bool emissive;         /* some instance emits */
	bool instances_moving; /* some instance is animated */
	bool lights_moving;    /* some emissive instance is animated */
	bool emission_keyed;   /* some material's emission has keys (geom rewrites materials and lights per frame) */
	bool camera_moving;
	bool anything_moving;  /* instances_moving || camera_moving */
	uint64_t triangles;    /* sum over instances */
	uint64_t unique_triangles; /* sum over meshes */
};

/* Loads a scene file into a (permanent arena). Returns 0 or an exit code
 * after printing "file:line: what is wrong". */
int scene_load(arena *a, const char *path, struct scene *out);
/* The same from text in memory (fuzzing, tests): name is used in messages,
 * dir is where relative mesh paths start (NULL: the working directory). */
int scene_parse(arena *a, const char *name, const char *dir, const uint8_t *data, size_t size,
		struct scene *out);
/* The built-in Cornell box (red/green walls, area light, mirror sphere,
 * diffuse box); same as scenes/cornell.scene. */
void scene_builtin_cornell(arena *a, struct scene *out);
/* A camera at the centre of a closed diffuse sphere (radius 5, albedo rho,
 * emission le, seen from inside): the furnace test of the path tracer, whose
 * answer is le * sum_{k=0..B} rho^k (selftest.c, tests/gpu/test_render.c). */
void scene_builtin_closed_sphere(arena *a, struct scene *out, float rho, float le);
/* spec: NULL or "builtin:cornell" for the built-in box, else a scene file. */
int scene_open(arena *a, const char *spec, struct scene *out);
/* What s calls for (struct scene_features above). */
void scene_features_of(const struct scene *s, struct scene_features *f);

/* Object-to-world of instance i at time t (base transform then animation). */
void scene_instance_matrix(const struct scene_instance *inst, double t, float out[16]);
/* Material m's emission at time t: its keys (linear, or a jump at a
 * `step` key; the first key's before it, the last's after it), else
 * m->emission. */
void scene_material_emission(const struct scene_material *m, double t, float out[3]);
/* Does m emit at any time (its emission or any key above zero)? */
bool scene_material_emits(const struct scene_material *m);
/* Camera position and target at time t. */
void scene_camera_at(const struct scene_camera *c, double t, float pos[3], float target[3]);
/* The up vector for a view from pos to target: the camera's up, unless the
 * view is (nearly) parallel to it (a top-down camera with the default up):
 * then up x (1,0,0) (or up x (0,0,1) when up is along x), negated when
 * looking the way up points. For the default up, looking down puts -z at
 * the top of the image, looking up +z. */
void scene_camera_up(const struct scene_camera *c, const float pos[3], const float target[3], float up[3]);
/* Refuses a scene whose motion is not finite at some time in [0, t_end]
 * (every instance's world matrix and the camera's view, at both ends, each
 * key and between keys). Returns 0 or FAUST_EXIT_INPUT after "scene: what". */
int scene_check_motion(const struct scene *s, double t_end);
/* Refuses a field of view whose pixel (fov / rows) is narrower than fp32 ray
 * directions resolve (SCENE_MIN_PIXEL_RAD). Returns 0 or FAUST_EXIT_INPUT. */
#define SCENE_MIN_PIXEL_RAD 1e-6
int scene_check_fov(const struct scene *s, uint32_t rows);

#endif
