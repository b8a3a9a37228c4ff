/* scene_parse.c: the text scene format (docs/scene-format.md) into a
 * struct scene (scene.h).
 *
 * One statement a line; '#' starts a comment. Two passes over the text:
 * the first counts statements so each array is pushed once; the second
 * parses. Materials and meshes must be defined before an instance uses
 * them, instances before their animation lines. Every mesh is put in Morton
 * order (mesh_order.h) once it is final, unless its `order` option says
 * sah or file.
 *
 * Memory: everything in the arena given; the scene text itself is read into
 * it too and stays (a few KiB). Mesh loading scratch is released.
 */
#include "err.h"
#include "mesh_load.h"
#include "mesh_order.h"
#include "meshgen.h"
#include "scene.h"
#include "subdivide.h"
#include "teapot.h"
#include "text.h"

#include <cglm/cglm.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define SCENE_PATH_MAX 4096
#define SUBDIVIDE_MAX 6
#define SPHERE_MAX 7

#define KEY_CAMERA UINT32_MAX

struct key {
	uint32_t target; /* instance, or KEY_CAMERA; `emit`: the material */
	float t;
	float p[3];      /* translation, or emission */
	bool step;       /* the value jumps at t */
	bool emit;       /* an `emit` line (a material's emission), else a `key` line */
	int line;
};

/* Names to indices (open addressing, linear probing, at most half full),
 * so a scene of 10^6 instances parses in linear time. The name is the first
 * member of each element of arr (materials, meshes, instances). */
struct names {
	const void *arr;
	size_t stride;
	uint32_t *slot; /* index into arr, UINT32_MAX: empty */
	uint32_t mask;
};

struct parser {
	arena *a;
	struct text_reader t;
	struct scene *s;
	const char *dir; /* of the scene file, for relative mesh paths */
	uint32_t cap_mat, cap_mesh, cap_inst, cap_key;
	struct key *keys;
	uint32_t key_count;
	struct names mat_names, mesh_names, inst_names;
	float *last_key_t; /* per instance, then the camera: the last key's time */
	float *last_emit_t; /* per material: the last `emit` key's time */
};

#define SHOW(len) ((int)((len) < 40 ? (len) : 40))

static int
word(struct parser *p, const char *what, const char **tok, size_t *len)
{
	if (!text_token(&p->t, tok, len))
		return err_input(p->t.name, p->t.line, "missing %s", what);
	return 0;
}

static int
read_vec3(struct parser *p, const char *what, float v[3])
{
	for (int k = 0; k < 3; k++)
		TRY(text_float(&p->t, what, &v[k]));
	return 0;
}

/* Whether the next token is a number (not consumed). */
static bool
next_is_number(struct parser *p)
{
	const uint8_t *save = p->t.p;
	const char *tok;
	size_t len;
	double d;
	bool r = text_token(&p->t, &tok, &len) && text_tok_float(tok, len, &d) == 0;
	p->t.p = save;
	return r;
}

static int
name_of(struct parser *p, const char *what, char out[SCENE_NAME_MAX])
{
	const char *tok;
	size_t len;
	TRY(word(p, what, &tok, &len));
	if (len >= SCENE_NAME_MAX)
		return err_input(p->t.name, p->t.line, "%s '%.*s' is too long (at most %d characters)",
				 what, SHOW(len), tok, SCENE_NAME_MAX - 1);
	memset(out, 0, SCENE_NAME_MAX);
	memcpy(out, tok, len);
	return 0;
}

static int
unexpected(struct parser *p, const char *where)
{
	const char *tok;
	size_t len;
	text_token(&p->t, &tok, &len);
	return err_input(p->t.name, p->t.line, "unknown option '%.*s' for %s", SHOW(len), tok, where);
}

static uint32_t
hash_name(const char *name)
{
	uint32_t h = 2166136261u; /* FNV-1a */
	for (; *name; name++)
		h = (h ^ (uint8_t)*name) * 16777619u;
	return h;
}

static bool
names_init(struct names *n, arena *a, const void *arr, size_t stride, uint32_t cap)
{
	uint32_t size = 16;
	while (size < 2ull * cap && size < (1u << 31))
		size *= 2;
	n->arr = arr;
	n->stride = stride;
	n->mask = size - 1;
	n->slot = arena_try_push(a, sizeof(uint32_t), size, _Alignof(uint32_t));
	if (n->slot)
		memset(n->slot, 0xff, sizeof(uint32_t) * size);
	return n->slot != NULL;
}

/* The index of name, or count (the caller's "absent", as the arrays' size). */
static uint32_t
find(const struct names *n, uint32_t count, const char *name)
{
	for (uint32_t h = hash_name(name) & n->mask;; h = (h + 1) & n->mask) {
		uint32_t i = n->slot[h];
		if (i == UINT32_MAX)
			return count;
		if (strcmp((const char *)n->arr + (size_t)i * n->stride, name) == 0)
			return i;
	}
}

/* Adds element i (its name already in arr); it must not be there yet. */
static void
names_add(struct names *n, uint32_t i)
{
	const char *name = (const char *)n->arr + (size_t)i * n->stride;
	uint32_t h = hash_name(name) & n->mask;
	while (n->slot[h] != UINT32_MAX)
		h = (h + 1) & n->mask;
	n->slot[h] = i;
}

static int
unit_axis(struct parser *p, float v[3])
{
	TRY(read_vec3(p, "axis", v));
	float l = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
	if (!(l > 1e-20f) || !isfinite(l))
		return err_input(p->t.name, p->t.line, "axis must not be zero");
	for (int k = 0; k < 3; k++)
		v[k] /= l;
	return 0;
}

/* degrees to radians in double, checked after the conversion: glm_rad's
 * float v * pi overflows for |v| above 1.08e38 */
static int
radians(struct parser *p, const char *what, float deg, float *out)
{
	*out = (float)((double)deg * M_PI / 180.0);
	if (!isfinite(*out))
		return err_input(p->t.name, p->t.line, "%s %g degrees is not finite in radians", what, (double)deg);
	return 0;
}

/* ---- statements ---- */

static int
parse_camera(struct parser *p)
{
	struct scene_camera *c = &p->s->camera;
	const char *tok;
	size_t len;
	while (text_token(&p->t, &tok, &len)) {
		if (text_tok_is(tok, len, "position"))
			TRY(read_vec3(p, "camera position", c->position));
		else if (text_tok_is(tok, len, "target"))
			TRY(read_vec3(p, "camera target", c->target));
		else if (text_tok_is(tok, len, "up"))
			TRY(unit_axis(p, c->up));
		else if (text_tok_is(tok, len, "fov")) {
			TRY(text_float(&p->t, "fov", &c->fov_y_deg));
			if (!(c->fov_y_deg > 0 && c->fov_y_deg < 180))
				return err_input(p->t.name, p->t.line, "fov must be in (0, 180) degrees");
		} else
			return err_input(p->t.name, p->t.line, "unknown option '%.*s' for camera",
					 SHOW(len), tok);
	}
	float d[3] = {c->target[0] - c->position[0], c->target[1] - c->position[1],
		      c->target[2] - c->position[2]};
	if (d[0] == 0 && d[1] == 0 && d[2] == 0)
		return err_input(p->t.name, p->t.line, "camera target equals its position");
	return 0;
}

/* A new object's name ("material", "mesh", "instance"): read, and refused
 * if one of its kind already has it. */
static int
new_name(struct parser *p, const char *kind, const struct names *n, uint32_t count, char out[SCENE_NAME_MAX])
{
	char what[32];
	snprintf(what, sizeof(what), "%s name", kind);
	TRY(name_of(p, what, out));
	if (find(n, count, out) != count)
		return err_input(p->t.name, p->t.line, "%s '%s' defined twice", kind, out);
	return 0;
}

static int
parse_material(struct parser *p)
{
	struct scene *s = p->s;
	struct scene_material *m = &s->materials[s->material_count];
	memset(m, 0, sizeof(*m));
	TRY(new_name(p, "material", &p->mat_names, s->material_count, m->name));
	const char *tok;
	size_t len;
	TRY(word(p, "material type (diffuse or mirror)", &tok, &len));
	if (text_tok_is(tok, len, "diffuse"))
		m->type = SCENE_MAT_DIFFUSE;
	else if (text_tok_is(tok, len, "mirror"))
		m->type = SCENE_MAT_MIRROR;
	else
		return err_input(p->t.name, p->t.line, "unknown material type '%.*s' (diffuse or mirror)",
				 SHOW(len), tok);
	TRY(read_vec3(p, "albedo", m->albedo));
	for (int k = 0; k < 3; k++)
		if (m->albedo[k] < 0 || m->albedo[k] > 1)
			return err_input(p->t.name, p->t.line, "albedo must be in [0, 1]");
	while (text_token(&p->t, &tok, &len)) {
		if (!text_tok_is(tok, len, "emission"))
			return err_input(p->t.name, p->t.line, "unknown option '%.*s' for material",
					 SHOW(len), tok);
		TRY(read_vec3(p, "emission", m->emission));
		for (int k = 0; k < 3; k++)
			if (m->emission[k] < 0)
				return err_input(p->t.name, p->t.line, "emission must not be negative");
	}
	names_add(&p->mat_names, s->material_count++);
	return 0;
}

static int
resolve_path(struct parser *p, const char *tok, size_t len, char out[SCENE_PATH_MAX], bool *asset)
{
	const char *rest = tok;
	size_t rlen = len;
	*asset = false;
	if (len >= 8 && memcmp(tok, "$ASSETS/", 8) == 0) {
		rest = tok + 8;
		rlen = len - 8;
		*asset = true;
	} else if (len >= 7 && memcmp(tok, "assets:", 7) == 0) {
		rest = tok + 7;
		rlen = len - 7;
		*asset = true;
	}
	int n;
	if (*asset) {
		const char *env = getenv("FAUST_ASSETS");
		if (env && *env)
			n = snprintf(out, SCENE_PATH_MAX, "%s/%.*s", env, (int)rlen, rest);
		else if (p->dir && *p->dir)
			/* scenes/ sits in the repository root, and so does assets/ */
			n = snprintf(out, SCENE_PATH_MAX, "%s/../assets/%.*s", p->dir, (int)rlen, rest);
		else
			n = snprintf(out, SCENE_PATH_MAX, "assets/%.*s", (int)rlen, rest);
	} else if (len > 0 && tok[0] == '/') {
		n = snprintf(out, SCENE_PATH_MAX, "%.*s", (int)len, tok);
	} else if (p->dir && *p->dir) {
		n = snprintf(out, SCENE_PATH_MAX, "%s/%.*s", p->dir, (int)len, tok);
	} else {
		n = snprintf(out, SCENE_PATH_MAX, "%.*s", (int)len, tok);
	}
	if (n < 0 || n >= SCENE_PATH_MAX || memchr(tok, '\0', len))
		return err_input(p->t.name, p->t.line, "bad mesh path");
	return 0;
}

static int
load_builtin(struct parser *p, const char *kind, size_t klen, struct scene_mesh *m, uint32_t level)
{
	arena *a = p->a;
	if (text_tok_is(kind, klen, "box")) {
		meshgen_box(a, m);
	} else if (text_tok_is(kind, klen, "quad") || text_tok_is(kind, klen, "plane")) {
		meshgen_quad(a, m);
	} else if (text_tok_is(kind, klen, "sphere")) {
		uint64_t tris = 20ull << (2 * level), verts = tris / 2 + 2;
		uint64_t need = verts * 24 + tris * 12 + (verts * 2 + 1) * 12 + tris * 12 + 1024;
		if (need > arena_left(a)) {
			err_input(p->t.name, p->t.line, "sphere level %u needs about %llu MiB, arena '%s' has %zu MiB left",
				  level, (unsigned long long)(need >> 20), a->name, arena_left(a) >> 20);
			return FAUST_EXIT_MEMORY;
		}
		meshgen_sphere(a, m, level);
	} else {
		int r = teapot_generate(a, m, level);
		if (r)
			return r == FAUST_EXIT_MEMORY ? r : err_input(p->t.name, p->t.line, "bad teapot");
	}
	return 0;
}

static int
normalize_mesh(struct parser *p, struct scene_mesh *m, bool normalize, float scale)
{
	mesh_compute_bounds(m);
	float c[3] = {0, 0, 0}, f = scale;
	if (normalize) {
		float ext = 0;
		for (int k = 0; k < 3; k++) {
			c[k] = 0.5f * (m->bounds_min[k] + m->bounds_max[k]);
			ext = fmaxf(ext, m->bounds_max[k] - m->bounds_min[k]);
		}
		/* finite positions and >= 1 triangle: ext > 0 unless all collapsed */
		if (ext > 0 && isfinite(ext))
			f = scale / ext;
	}
	for (uint32_t v = 0; v < m->vertex_count; v++)
		for (uint32_t k = 0; k < 3; k++)
			m->positions[v * 3 + k] = (m->positions[v * 3 + k] - c[k]) * f;
	mesh_compute_bounds(m);
	for (int k = 0; k < 3; k++)
		if (!isfinite(m->bounds_min[k]) || !isfinite(m->bounds_max[k]))
			return err_input(p->t.name, p->t.line, "mesh scale overflows (not finite)");
	return 0;
}

/* Triangle order of a mesh line's "order" option. */
enum tri_order {
	TRI_ORDER_MORTON,
	TRI_ORDER_SAH, /* the default: it traces fastest (README) */
	TRI_ORDER_FILE,
};

/* What a mesh line asks for, before anything is loaded. */
struct mesh_spec {
	const char *kind;
	size_t klen;
	uint32_t level; /* sphere or teapot */
	bool file, asset;
	char path[SCENE_PATH_MAX];
	uint64_t subdivide;
	enum tri_order order;
	bool normalize;
	float scale;
};

/* The kind and what it takes: a sphere or teapot level, a file's path. */
static int
parse_mesh_kind(struct parser *p, struct mesh_spec *ms)
{
	const char *tok;
	size_t len;
	TRY(word(p, "mesh kind (box, quad, sphere, teapot or file)", &ms->kind, &ms->klen));
	const char *kind = ms->kind;
	size_t klen = ms->klen;
	ms->file = text_tok_is(kind, klen, "file");
	if (text_tok_is(kind, klen, "sphere") || text_tok_is(kind, klen, "teapot")) {
		bool sphere = text_tok_is(kind, klen, "sphere");
		uint64_t lv;
		TRY(text_uint(&p->t, sphere ? "sphere level" : "teapot level", sphere ? SPHERE_MAX : TEAPOT_MAX_LEVEL,
			      &lv));
		if (!sphere && lv == 0)
			return err_input(p->t.name, p->t.line, "teapot level must be at least 1");
		ms->level = (uint32_t)lv;
	} else if (ms->file) {
		TRY(word(p, "mesh file path", &tok, &len));
		TRY(resolve_path(p, tok, len, ms->path, &ms->asset));
	} else if (!text_tok_is(kind, klen, "box") && !text_tok_is(kind, klen, "quad") &&
		   !text_tok_is(kind, klen, "plane")) {
		return err_input(p->t.name, p->t.line,
				 "unknown mesh kind '%.*s' (box, quad, plane, sphere, teapot or file)", SHOW(klen),
				 kind);
	}
	return 0;
}

/* The options after the kind: subdivide N, order O, normalize, scale S. */
static int
parse_mesh_options(struct parser *p, struct mesh_spec *ms)
{
	static const char *const orders[] = {
		[TRI_ORDER_MORTON] = "morton", [TRI_ORDER_SAH] = "sah", [TRI_ORDER_FILE] = "file"};
	const char *tok;
	size_t len;
	while (text_more(&p->t)) {
		const uint8_t *save = p->t.p;
		text_token(&p->t, &tok, &len);
		if (text_tok_is(tok, len, "subdivide")) {
			TRY(text_uint(&p->t, "subdivide level", SUBDIVIDE_MAX, &ms->subdivide));
		} else if (text_tok_is(tok, len, "order")) {
			TRY(word(p, "triangle order (morton, sah or file)", &tok, &len));
			uint32_t o = 0;
			while (o < ARRAY_SIZE(orders) && !text_tok_is(tok, len, orders[o]))
				o++;
			if (o == ARRAY_SIZE(orders))
				return err_input(p->t.name, p->t.line,
						 "unknown triangle order '%.*s' (morton, sah or file)", SHOW(len), tok);
			ms->order = (enum tri_order)o;
		} else if (text_tok_is(tok, len, "normalize")) {
			ms->normalize = true;
		} else if (text_tok_is(tok, len, "scale")) {
			TRY(text_float(&p->t, "mesh scale", &ms->scale));
			if (!(ms->scale > 0))
				return err_input(p->t.name, p->t.line, "mesh scale must be positive");
		} else {
			p->t.p = save;
			return unexpected(p, "mesh");
		}
	}
	return 0;
}

/* Loads (or generates) the mesh, then subdivides, normalizes and orders it. */
static int
build_mesh(struct parser *p, const struct mesh_spec *ms, const char *name, struct scene_mesh *m)
{
	int line = p->t.line;
	arena_temp tmp = arena_temp_begin(p->a);
	if (ms->file) {
		/* named against the scene line; errors inside the file name the file */
		if (access(ms->path, R_OK) != 0)
			return err_input(p->t.name, line, "cannot open mesh file '%s': %s%s", ms->path,
					 strerror(errno),
					 ms->asset ? " (run tools/fetch-assets or set FAUST_ASSETS)" : "");
		TRY(mesh_load_file(p->a, ms->path, m));
	} else {
		TRY(load_builtin(p, ms->kind, ms->klen, m, ms->level));
	}
	if (ms->subdivide > 0) {
		struct scene_mesh out;
		int r = subdivide_loop(p->a, name, m, (uint32_t)ms->subdivide, &out);
		if (r) {
			arena_temp_end(tmp);
			return r;
		}
		mesh_keep(tmp, &out);
		*m = out;
	}
	if (ms->normalize || ms->scale != 1)
		TRY(normalize_mesh(p, m, ms->normalize, ms->scale));
	if (ms->order == TRI_ORDER_MORTON)
		TRY(mesh_order_morton(p->a, m));
	else if (ms->order == TRI_ORDER_SAH)
		TRY(mesh_order_sah(p->a, m));
	return 0;
}

static int
parse_mesh(struct parser *p)
{
	struct scene *s = p->s;
	struct scene_mesh *m = &s->meshes[s->mesh_count];
	char name[SCENE_NAME_MAX];
	TRY(new_name(p, "mesh", &p->mesh_names, s->mesh_count, name));
	struct mesh_spec ms = {.order = TRI_ORDER_SAH, .scale = 1};
	TRY(parse_mesh_kind(p, &ms));
	TRY(parse_mesh_options(p, &ms));
	TRY(build_mesh(p, &ms, name, m));
	memset(m->name, 0, sizeof(m->name));
	memcpy(m->name, name, sizeof(name));
	names_add(&p->mesh_names, s->mesh_count++);
	return 0;
}

static int
parse_instance(struct parser *p)
{
	struct scene *s = p->s;
	struct scene_instance *in = &s->instances[s->instance_count];
	memset(in, 0, sizeof(*in));
	TRY(new_name(p, "instance", &p->inst_names, s->instance_count, in->name));
	if (strcmp(in->name, "camera") == 0) /* never in inst_names: refused here the first time */
		return err_input(p->t.name, p->t.line, "'camera' is reserved, not an instance name");
	char ref[SCENE_NAME_MAX];
	TRY(name_of(p, "mesh name", ref));
	in->mesh = find(&p->mesh_names, s->mesh_count, ref);
	if (in->mesh == s->mesh_count)
		return err_input(p->t.name, p->t.line, "undefined mesh '%s'", ref);
	TRY(name_of(p, "material name", ref));
	in->material = find(&p->mat_names, s->material_count, ref);
	if (in->material == s->material_count)
		return err_input(p->t.name, p->t.line, "undefined material '%s'", ref);
	mat4 m;
	glm_mat4_identity(m);
	const char *tok;
	size_t len;
	/* operations compose left to right (OpenGL's matrix stack): the last
	 * written is applied to the object first */
	while (text_token(&p->t, &tok, &len)) {
		if (text_tok_is(tok, len, "translate")) {
			vec3 v = {0, 0, 0};
			TRY(read_vec3(p, "translation", v));
			glm_translate(m, v);
		} else if (text_tok_is(tok, len, "rotate")) {
			float deg;
			vec3 axis = {0, 1, 0};
			TRY(text_float(&p->t, "rotation angle", &deg));
			TRY(unit_axis(p, axis));
			float rad;
			TRY(radians(p, "rotation angle", deg, &rad));
			if (rad != 0)
				glm_rotate(m, rad, axis);
		} else if (text_tok_is(tok, len, "scale")) {
			vec3 v = {0, 0, 0};
			TRY(text_float(&p->t, "scale", &v[0]));
			v[1] = v[2] = v[0];
			if (next_is_number(p)) {
				TRY(text_float(&p->t, "scale", &v[1]));
				TRY(text_float(&p->t, "scale", &v[2]));
			}
			if (v[0] == 0 || v[1] == 0 || v[2] == 0)
				return err_input(p->t.name, p->t.line, "scale must not be zero");
			glm_scale(m, v);
		} else {
			return err_input(p->t.name, p->t.line, "unknown option '%.*s' for instance",
					 SHOW(len), tok);
		}
	}
	memcpy(in->transform, m, sizeof(mat4));
	for (int k = 0; k < 16; k++)
		if (!isfinite(in->transform[k]))
			return err_input(p->t.name, p->t.line, "transform overflows (not finite)");
	names_add(&p->inst_names, s->instance_count++);
	return 0;
}

/* The animation of an instance or the camera named by the next token;
 * NULL after a message. */
static struct scene_anim *
anim_target(struct parser *p, uint32_t *index)
{
	char name[SCENE_NAME_MAX];
	if (name_of(p, "animation target (an instance or camera)", name) != 0)
		return NULL;
	struct scene *s = p->s;
	if (strcmp(name, "camera") == 0) {
		*index = KEY_CAMERA;
		return &s->camera.anim;
	}
	uint32_t i = find(&p->inst_names, s->instance_count, name);
	if (i == s->instance_count) {
		err_input(p->t.name, p->t.line, "undefined instance '%s'", name);
		return NULL;
	}
	*index = i;
	return &s->instances[i].anim;
}

static int
parse_spin_orbit(struct parser *p, bool orbit)
{
	uint32_t target = 0;
	struct scene_anim *an = anim_target(p, &target);
	if (!an)
		return FAUST_EXIT_INPUT;
	if (an->kind != SCENE_ANIM_NONE)
		return err_input(p->t.name, p->t.line, "target already has an animation");
	bool axis = false, speed = false, center = false;
	const char *tok;
	size_t len;
	float v;
	while (text_token(&p->t, &tok, &len)) {
		if (text_tok_is(tok, len, "axis")) {
			TRY(unit_axis(p, an->axis));
			axis = true;
		} else if (text_tok_is(tok, len, "center") && orbit) {
			TRY(read_vec3(p, "center", an->center));
			center = true;
		} else if (text_tok_is(tok, len, "speed")) {
			TRY(text_float(&p->t, "speed", &v));
			TRY(radians(p, "speed", v, &an->speed));
			speed = true;
		} else if (text_tok_is(tok, len, "phase")) {
			TRY(text_float(&p->t, "phase", &v));
			TRY(radians(p, "phase", v, &an->phase));
		} else {
			return err_input(p->t.name, p->t.line, "unknown option '%.*s' for %s", SHOW(len),
					 tok, orbit ? "orbit" : "spin");
		}
	}
	if (!axis || !speed || (orbit && !center))
		return err_input(p->t.name, p->t.line, "%s needs %s", orbit ? "orbit" : "spin",
				 orbit ? "center, axis and speed" : "axis and speed");
	an->kind = orbit ? SCENE_ANIM_ORBIT : SCENE_ANIM_SPIN;
	return 0;
}

/* The optional `step` at the end of a `key` or `emit` line. */
static int
step_option(struct parser *p, const char *where, bool *step)
{
	const uint8_t *save = p->t.p;
	const char *tok;
	size_t len;
	*step = false;
	if (text_token(&p->t, &tok, &len) && text_tok_is(tok, len, "step"))
		*step = true;
	else
		p->t.p = save;
	if (text_more(&p->t))
		return unexpected(p, where);
	return 0;
}

/* `emit MATERIAL TIME R G B [step]`: a key of the material's emission. */
static int
parse_emit(struct parser *p)
{
	struct scene *s = p->s;
	struct key *k = &p->keys[p->key_count];
	memset(k, 0, sizeof(*k));
	char name[SCENE_NAME_MAX];
	TRY(name_of(p, "material", name));
	k->target = find(&p->mat_names, s->material_count, name);
	if (k->target == s->material_count)
		return err_input(p->t.name, p->t.line, "undefined material '%s'", name);
	TRY(text_float(&p->t, "emit time", &k->t));
	TRY(read_vec3(p, "emission", k->p));
	for (int c = 0; c < 3; c++)
		if (k->p[c] < 0)
			return err_input(p->t.name, p->t.line, "emission must not be negative");
	TRY(step_option(p, "emit", &k->step));
	struct scene_material *m = &s->materials[k->target];
	float *last = &p->last_emit_t[k->target];
	if (m->emit_key_count > 0 && !(k->t > *last))
		return err_input(p->t.name, p->t.line, "emit time %g is not after the previous key's %g", (double)k->t,
				 (double)*last);
	*last = k->t;
	k->emit = true;
	k->line = p->t.line;
	m->emit_key_count++;
	p->key_count++;
	return 0;
}

static int
parse_key(struct parser *p)
{
	struct key *k = &p->keys[p->key_count];
	memset(k, 0, sizeof(*k));
	struct scene_anim *an = anim_target(p, &k->target);
	if (!an)
		return FAUST_EXIT_INPUT;
	if (an->kind != SCENE_ANIM_NONE && an->kind != SCENE_ANIM_PATH)
		return err_input(p->t.name, p->t.line, "target already has an animation");
	TRY(text_float(&p->t, "key time", &k->t));
	TRY(read_vec3(p, "key position", k->p));
	TRY(step_option(p, "key", &k->step));
	/* keys of one target must come in time order */
	float *last = &p->last_key_t[k->target == KEY_CAMERA ? p->s->instance_count : k->target];
	if (an->key_count > 0 && !(k->t > *last))
		return err_input(p->t.name, p->t.line, "key time %g is not after the previous key's %g", (double)k->t,
				 (double)*last);
	*last = k->t;
	k->line = p->t.line;
	an->kind = SCENE_ANIM_PATH;
	an->key_count++;
	p->key_count++;
	return 0;
}

static int
parse_line(struct parser *p, const char *kw, size_t len)
{
	struct scene *s = p->s;
	if (text_tok_is(kw, len, "name")) {
		const char *tok;
		size_t n;
		TRY(word(p, "scene name", &tok, &n));
		memset(s->name, 0, sizeof(s->name));
		memcpy(s->name, tok, n < sizeof(s->name) - 1 ? n : sizeof(s->name) - 1);
	} else if (text_tok_is(kw, len, "time_step")) {
		/* double: 1/30 written out should stay 1/30 */
		const char *tok;
		size_t n;
		double ts;
		TRY(word(p, "time_step", &tok, &n));
		if (text_tok_float(tok, n, &ts) != 0)
			return err_input(p->t.name, p->t.line, "bad number for time_step: '%.*s'", SHOW(n), tok);
		if (!(ts > 0))
			return err_input(p->t.name, p->t.line, "time_step must be positive");
		s->time_step = ts;
	} else if (text_tok_is(kw, len, "camera")) {
		return parse_camera(p);
	} else if (text_tok_is(kw, len, "material")) {
		return parse_material(p);
	} else if (text_tok_is(kw, len, "mesh")) {
		return parse_mesh(p);
	} else if (text_tok_is(kw, len, "instance")) {
		return parse_instance(p);
	} else if (text_tok_is(kw, len, "spin") || text_tok_is(kw, len, "orbit")) {
		return parse_spin_orbit(p, len == 5);
	} else if (text_tok_is(kw, len, "key")) {
		return parse_key(p);
	} else if (text_tok_is(kw, len, "emit")) {
		return parse_emit(p);
	} else {
		return err_input(p->t.name, p->t.line, "unknown keyword '%.*s'", SHOW(len), kw);
	}
	if (text_more(&p->t))
		return unexpected(p, "this line");
	return 0;
}

/* Hands each target its keys as contiguous arrays, in one pass over them:
 * `key` lines to instances and the camera, `emit` lines to materials. */
static void
gather_keys(struct parser *p)
{
	struct scene *s = p->s;
	for (uint32_t target = 0; target <= s->instance_count; target++) {
		struct scene_anim *an = target == s->instance_count ? &s->camera.anim : &s->instances[target].anim;
		if (an->kind != SCENE_ANIM_PATH)
			continue;
		an->key_times = arena_push(p->a, float, an->key_count);
		an->key_pos = arena_push(p->a, float, 3u * an->key_count);
		an->key_step = arena_push(p->a, uint8_t, an->key_count);
		an->key_count = 0; /* refilled below */
	}
	for (uint32_t i = 0; i < s->material_count; i++) {
		struct scene_material *m = &s->materials[i];
		if (m->emit_key_count == 0)
			continue;
		m->emit_times = arena_push(p->a, float, m->emit_key_count);
		m->emit_values = arena_push(p->a, float, 3u * m->emit_key_count);
		m->emit_step = arena_push(p->a, uint8_t, m->emit_key_count);
		m->emit_key_count = 0;
	}
	for (uint32_t i = 0; i < p->key_count; i++) {
		const struct key *k = &p->keys[i];
		if (k->emit) {
			struct scene_material *m = &s->materials[k->target];
			m->emit_times[m->emit_key_count] = k->t;
			memcpy(&m->emit_values[m->emit_key_count * 3u], k->p, sizeof(float) * 3);
			m->emit_step[m->emit_key_count++] = k->step;
			continue;
		}
		struct scene_anim *an = k->target == KEY_CAMERA ? &s->camera.anim : &s->instances[k->target].anim;
		an->key_times[an->key_count] = k->t;
		memcpy(&an->key_pos[an->key_count * 3u], k->p, sizeof(float) * 3);
		an->key_step[an->key_count] = k->step;
		an->key_count++;
	}
}

int
scene_parse(arena *a, const char *name, const char *dir, const uint8_t *data, size_t size,
	    struct scene *out)
{
	struct parser p;
	memset(&p, 0, sizeof(p));
	memset(out, 0, sizeof(*out));
	p.a = a;
	p.s = out;
	p.dir = dir;
	TRY(err_text_nul(name, data, size));
	/* pass 1: how many of each */
	text_init(&p.t, name, data, size, '#');
	do {
		const char *kw;
		size_t len;
		if (!text_token(&p.t, &kw, &len))
			continue;
		if (text_tok_is(kw, len, "material"))
			p.cap_mat++;
		else if (text_tok_is(kw, len, "mesh"))
			p.cap_mesh++;
		else if (text_tok_is(kw, len, "instance"))
			p.cap_inst++;
		else if (text_tok_is(kw, len, "key") || text_tok_is(kw, len, "emit"))
			p.cap_key++;
	} while (text_next_line(&p.t));
	out->materials = arena_try_push(a, sizeof(struct scene_material), p.cap_mat, 16);
	out->meshes = arena_try_push(a, sizeof(struct scene_mesh), p.cap_mesh, 16);
	out->instances = arena_try_push(a, sizeof(struct scene_instance), p.cap_inst, 16);
	p.keys = arena_try_push(a, sizeof(struct key), p.cap_key, 16);
	p.last_key_t = arena_try_push(a, sizeof(float), p.cap_inst + 1u, 16);
	p.last_emit_t = arena_try_push(a, sizeof(float), p.cap_mat + 1u, 16);
	if (!out->materials || !out->meshes || !out->instances || !p.keys || !p.last_key_t || !p.last_emit_t ||
	    !names_init(&p.mat_names, a, out->materials, sizeof(struct scene_material), p.cap_mat) ||
	    !names_init(&p.mesh_names, a, out->meshes, sizeof(struct scene_mesh), p.cap_mesh) ||
	    !names_init(&p.inst_names, a, out->instances, sizeof(struct scene_instance), p.cap_inst)) {
		err_input(name, 0, "scene does not fit: arena '%s' has %zu bytes left", a->name,
			  arena_left(a));
		return FAUST_EXIT_MEMORY;
	}
	/* defaults */
	const char *base = strrchr(name, '/');
	snprintf(out->name, sizeof(out->name), "%s", base ? base + 1 : name);
	out->time_step = 1.0 / 30.0;
	out->camera.position[2] = 5;
	out->camera.up[1] = 1;
	out->camera.fov_y_deg = 40;

	/* pass 2 */
	text_init(&p.t, name, data, size, '#');
	do {
		const char *kw;
		size_t len;
		if (!text_token(&p.t, &kw, &len))
			continue;
		TRY(parse_line(&p, kw, len));
	} while (text_next_line(&p.t));
	if (out->instance_count == 0)
		return err_input(name, p.t.line, "scene has no instances");
	gather_keys(&p);
	return 0;
}

int
scene_load(arena *a, const char *path, struct scene *out)
{
	uint8_t *data = NULL;
	size_t size = 0;
	TRY(mesh_read_file(a, path, &data, &size));
	char dir[SCENE_PATH_MAX];
	const char *slash = strrchr(path, '/');
	if (!slash)
		snprintf(dir, sizeof(dir), ".");
	else if ((size_t)(slash - path) >= sizeof(dir))
		return err_input(path, 0, "path too long");
	else
		snprintf(dir, sizeof(dir), "%.*s", (int)(slash - path), path);
	if (slash == path)
		snprintf(dir, sizeof(dir), "/");
	return scene_parse(a, path, dir, data, size, out);
}
