/* scene_anim.c: instance and camera motion at a time t (see scene.h). */
#include "scene.h"

#include "err.h"

#include <cglm/cglm.h>
#include <math.h>
#include <string.h>

/* The value of n keys (times, 3 values each) at time t: linear between
 * two keys, or the earlier key's until a step key's time; clamped to the
 * first and last key outside them. step may be NULL (all linear). */
static void
keys_eval(const float *times, const float *vals, const uint8_t *step, uint32_t n, double t, float out[3])
{
	uint32_t k = 0;
	if (t <= times[0]) {
		memcpy(out, &vals[0], sizeof(float) * 3);
		return;
	}
	if (t >= times[n - 1]) {
		memcpy(out, &vals[(n - 1) * 3], sizeof(float) * 3);
		return;
	}
	while (k + 1 < n && t >= times[k + 1])
		k++;
	double t0 = times[k], t1 = times[k + 1];
	float f = step && step[k + 1] ? 0.0f : (float)((t - t0) / (t1 - t0));
	for (uint32_t i = 0; i < 3; i++)
		out[i] = vals[k * 3 + i] * (1 - f) + vals[(k + 1) * 3 + i] * f;
}

void
scene_material_emission(const struct scene_material *m, double t, float out[3])
{
	if (m->emit_key_count == 0) {
		memcpy(out, m->emission, sizeof(float) * 3);
		return;
	}
	keys_eval(m->emit_times, m->emit_values, m->emit_step, m->emit_key_count, t, out);
}

bool
scene_material_emits(const struct scene_material *m)
{
	const float *e = m->emission;
	if (m->emit_key_count == 0)
		return e[0] > 0 || e[1] > 0 || e[2] > 0;
	for (uint32_t k = 0; k < 3 * m->emit_key_count; k++)
		if (m->emit_values[k] > 0)
			return true;
	return false;
}

/* 4x4 affine motion of an animation at time t (identity for NONE).
 * origin: the point a SPIN turns about (the instance's own origin). */
static void
anim_matrix(const struct scene_anim *an, double t, const float origin[3], mat4 out)
{
	glm_mat4_identity(out);
	switch (an->kind) {
	case SCENE_ANIM_SPIN:
	case SCENE_ANIM_ORBIT: {
		vec3 c, axis;
		memcpy(c, an->kind == SCENE_ANIM_SPIN ? origin : an->center, sizeof(vec3));
		memcpy(axis, an->axis, sizeof(vec3));
		/* angle kept in double until the end: t grows without bound in a kiosk */
		double ang = fmod((double)an->phase + (double)an->speed * t, 2.0 * M_PI);
		glm_translate(out, c);
		glm_rotate(out, (float)ang, axis);
		vec3 nc = {-c[0], -c[1], -c[2]};
		glm_translate(out, nc);
		break;
	}
	case SCENE_ANIM_PATH: {
		vec3 p = {0, 0, 0};
		if (an->key_count > 0)
			keys_eval(an->key_times, an->key_pos, an->key_step, an->key_count, t, p);
		glm_translate(out, p);
		break;
	}
	default:
		break;
	}
}

void
scene_instance_matrix(const struct scene_instance *inst, double t, float out[16])
{
	mat4 base, motion, world;
	memcpy(base, inst->transform, sizeof(mat4));
	anim_matrix(&inst->anim, t, inst->transform + 12, motion);
	glm_mat4_mul(motion, base, world);
	memcpy(out, world, sizeof(mat4));
}

void
scene_camera_at(const struct scene_camera *c, double t, float pos[3], float target[3])
{
	/* The camera's animation moves position and target rigidly; a spin
	 * turns the camera about its own position (a pan). */
	mat4 m;
	anim_matrix(&c->anim, t, c->position, m);
	vec4 p = {c->position[0], c->position[1], c->position[2], 1}, q;
	vec4 g = {c->target[0], c->target[1], c->target[2], 1};
	glm_mat4_mulv(m, p, q);
	memcpy(pos, q, sizeof(float) * 3);
	glm_mat4_mulv(m, g, q);
	memcpy(target, q, sizeof(float) * 3);
}

void
scene_camera_up(const struct scene_camera *c, const float pos[3], const float target[3], float up[3])
{
	vec3 d = {target[0] - pos[0], target[1] - pos[1], target[2] - pos[2]}, u, x;
	memcpy(u, c->up, sizeof(vec3));
	glm_vec3_normalize(d);
	glm_vec3_cross(d, u, x);
	if (glm_vec3_norm(x) >= 1e-4f) {
		memcpy(up, u, sizeof(vec3));
		return;
	}
	vec3 axis = {1, 0, 0};
	if (fabsf(u[0]) > 0.9f)
		axis[0] = 0, axis[2] = 1;
	glm_vec3_cross(u, axis, x);
	glm_vec3_normalize(x);
	float sign = glm_vec3_dot(d, u) > 0 ? -1.0f : 1.0f;
	for (int k = 0; k < 3; k++)
		up[k] = sign * x[k];
}

static bool
finite16(const float *m)
{
	for (int k = 0; k < 16; k++)
		if (!isfinite(m[k]))
			return false;
	return true;
}

/* the times at which motion is checked: both ends, every key and the
 * midpoints between keys (a path is linear between them) */
static bool
motion_finite(const struct scene_anim *an, double t_end, bool (*ok)(const void *obj, double t), const void *obj,
	      double *bad_t)
{
	double ts[2] = {0, t_end};
	for (int i = 0; i < 2; i++)
		if (!ok(obj, ts[i])) {
			*bad_t = ts[i];
			return false;
		}
	if (an->kind != SCENE_ANIM_PATH)
		return true; /* spin and orbit: the angle is linear in t, finite at both ends */
	for (uint32_t k = 0; k < an->key_count; k++) {
		double t = an->key_times[k], mid = k + 1 < an->key_count ? 0.5 * (t + an->key_times[k + 1]) : t;
		if (t > t_end)
			break;
		if (mid > t_end)
			mid = t; /* t_end itself was checked above */
		if (!ok(obj, t) || !ok(obj, mid)) {
			*bad_t = ok(obj, t) ? mid : t;
			return false;
		}
	}
	return true;
}

static bool
instance_ok(const void *obj, double t)
{
	float m[16];
	scene_instance_matrix(obj, t, m);
	return finite16(m);
}

static bool
camera_ok(const void *obj, double t)
{
	const struct scene_camera *c = obj;
	vec3 pos, tgt, up;
	mat4 view;
	scene_camera_at(c, t, pos, tgt);
	scene_camera_up(c, pos, tgt, up);
	vec3 d = {tgt[0] - pos[0], tgt[1] - pos[1], tgt[2] - pos[2]};
	if (!(glm_vec3_norm(d) > 0))
		return false;
	glm_lookat_rh(pos, tgt, up, view);
	return finite16(&view[0][0]);
}

int
scene_check_motion(const struct scene *s, double t_end)
{
	double bad = 0;
	for (uint32_t i = 0; i < s->instance_count; i++) {
		const struct scene_instance *in = &s->instances[i];
		if (in->anim.kind != SCENE_ANIM_NONE && !motion_finite(&in->anim, t_end, instance_ok, in, &bad))
			return err_input(s->name, 0,
					 "instance '%s': its transform is not finite at time %g s (the run reaches %g s)",
					 in->name, bad, t_end);
	}
	if (!motion_finite(&s->camera.anim, t_end, camera_ok, &s->camera, &bad))
		return err_input(s->name, 0, "the camera's view is not finite at time %g s (the run reaches %g s)", bad,
				 t_end);
	return 0;
}

int
scene_check_fov(const struct scene *s, uint32_t rows)
{
	double pixel = (double)s->camera.fov_y_deg * M_PI / 180.0 / rows;
	if (pixel >= SCENE_MIN_PIXEL_RAD)
		return 0;
	return err_input(s->name, 0,
			 "camera fov %g degrees over %u rows: a pixel covers %.2g rad, below the %g rad fp32 ray "
			 "directions resolve (every pixel would see the same point): widen fov or lower --size",
			 (double)s->camera.fov_y_deg, rows, pixel, SCENE_MIN_PIXEL_RAD);
}
