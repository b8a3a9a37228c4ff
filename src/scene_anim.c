/* scene_anim.c: instance and camera motion at a time t (see scene.h). */
#include "scene.h"

#include <cglm/cglm.h>
#include <math.h>
#include <string.h>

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
		uint32_t n = an->key_count;
		if (n == 0)
			break;
		if (t <= an->key_times[0]) {
			memcpy(p, &an->key_pos[0], sizeof(vec3));
		} else if (t >= an->key_times[n - 1]) {
			memcpy(p, &an->key_pos[(n - 1) * 3], sizeof(vec3));
		} else {
			uint32_t k = 0;
			while (k + 1 < n && t >= an->key_times[k + 1])
				k++;
			double t0 = an->key_times[k], t1 = an->key_times[k + 1];
			float f = (float)((t - t0) / (t1 - t0));
			for (int i = 0; i < 3; i++)
				p[i] = an->key_pos[k * 3 + (uint32_t)i] * (1 - f) +
				       an->key_pos[(k + 1) * 3 + (uint32_t)i] * f;
		}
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
