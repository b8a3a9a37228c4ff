/* test_anim.c: instance and camera motion (src/scene_anim.c) against the
 * analytic orbit, spin and keyframe path, also through the scene parser.
 *
 * Tolerance: matrices are float; entries and positions here are O(1)..O(3),
 * each goes through a handful of float products and sums, so errors are a
 * few ulp of 4 (~5e-7 each): 1e-5 leaves a margin of 20. */
#include "scene.h"
#include "support.h"

#include <string.h>

#define TOL 1e-5

/* rotation of v about the y axis by a (right-handed) */
static void
rot_y(double a, const double v[3], double out[3])
{
	out[0] = v[0] * cos(a) + v[2] * sin(a);
	out[1] = v[1];
	out[2] = -v[0] * sin(a) + v[2] * cos(a);
}

static void
translate(float m[16], float x, float y, float z)
{
	memset(m, 0, sizeof(float) * 16);
	m[0] = m[5] = m[10] = m[15] = 1;
	m[12] = x;
	m[13] = y;
	m[14] = z;
}

TEST(orbit_matches_analytic)
{
	struct scene_instance in;
	memset(&in, 0, sizeof(in));
	translate(in.transform, 2, 1, 0.5f);
	in.anim.kind = SCENE_ANIM_ORBIT;
	in.anim.axis[1] = 1;
	in.anim.center[0] = 1;
	in.anim.speed = 0.7f;
	in.anim.phase = 0.3f;
	const double dt = 1.0 / 30.0;
	/* frame k and k-1 (the previous positions motion vectors use), early
	 * and after 11 days of kiosk time */
	static const double t0s[] = {0, 1e6};
	for (size_t s = 0; s < 2; s++)
		for (int k = 1; k <= 90; k++)
			for (int prev = 0; prev <= 1; prev++) {
				double t = t0s[s] + (k - prev) * dt;
				float m[16];
				scene_instance_matrix(&in, t, m);
				double a = fmod((double)in.anim.phase + (double)in.anim.speed * t, 2 * M_PI);
				double rel[3] = {2 - 1, 1, 0.5}, r[3];
				rot_y(a, rel, r);
				CHECK_NEAR(m[12], 1 + r[0], TOL);
				CHECK_NEAR(m[13], r[1], TOL);
				CHECK_NEAR(m[14], r[2], TOL);
				/* the object turns with the orbit: its x axis is R e_x */
				double ex[3] = {1, 0, 0}, rx[3];
				rot_y(a, ex, rx);
				CHECK_NEAR(m[0], rx[0], TOL);
				CHECK_NEAR(m[2], rx[2], TOL);
			}
}

TEST(spin_matches_analytic)
{
	struct scene_instance in;
	memset(&in, 0, sizeof(in));
	translate(in.transform, -1, 0.5f, 2);
	in.transform[0] = in.transform[5] = in.transform[10] = 0.5f; /* scale 0.5 */
	in.anim.kind = SCENE_ANIM_SPIN;
	in.anim.axis[1] = 1;
	in.anim.speed = -1.3f;
	for (int k = 0; k < 60; k++) {
		double t = k / 30.0;
		float m[16];
		scene_instance_matrix(&in, t, m);
		/* the origin stays put; object point (1, 0, 0) -> p0 + R (0.5, 0, 0) */
		CHECK_NEAR(m[12], -1, TOL);
		CHECK_NEAR(m[13], 0.5, TOL);
		CHECK_NEAR(m[14], 2, TOL);
		double a = (double)in.anim.speed * t, v[3] = {0.5, 0, 0}, r[3];
		rot_y(a, v, r);
		CHECK_NEAR(m[0] + m[12], -1 + r[0], TOL);
		CHECK_NEAR(m[2] + m[14], 2 + r[2], TOL);
	}
}

TEST(keyframes_exact_and_linear)
{
	float times[3] = {0, 1, 3};
	float pos[9] = {0, 0, 0, 1, 2, 3, -1, 0, 1};
	struct scene_instance in;
	memset(&in, 0, sizeof(in));
	translate(in.transform, 0, 0, 0);
	in.anim.kind = SCENE_ANIM_PATH;
	in.anim.key_count = 3;
	in.anim.key_times = times;
	in.anim.key_pos = pos;
	float m[16];
	for (int k = 0; k < 3; k++) {
		scene_instance_matrix(&in, times[k], m);
		/* at a key the position is the key, exactly */
		CHECK(m[12] == pos[k * 3] && m[13] == pos[k * 3 + 1] && m[14] == pos[k * 3 + 2],
		      "key %d: (%g %g %g)", k, (double)m[12], (double)m[13], (double)m[14]);
	}
	/* linear between keys: compare with the lerp, and second differences vanish */
	for (int seg = 0; seg < 2; seg++) {
		double ta = times[seg], tb = times[seg + 1];
		double prev2[3] = {0}, prev1[3] = {0};
		for (int i = 1; i < 50; i++) {
			double t = ta + (tb - ta) * i / 50.0, f = (t - ta) / (tb - ta);
			scene_instance_matrix(&in, t, m);
			for (int c = 0; c < 3; c++) {
				double want = pos[seg * 3 + c] * (1 - f) + pos[(seg + 1) * 3 + c] * f;
				CHECK_NEAR(m[12 + c], want, 1e-6);
				if (i >= 3)
					CHECK_NEAR(m[12 + c] - 2 * prev1[c] + prev2[c], 0, 1e-6);
				prev2[c] = prev1[c];
				prev1[c] = m[12 + c];
			}
		}
	}
	/* clamped outside */
	scene_instance_matrix(&in, -5, m);
	CHECK(m[12] == 0 && m[13] == 0 && m[14] == 0, "before the first key");
	scene_instance_matrix(&in, 99, m);
	CHECK(m[12] == -1 && m[13] == 0 && m[14] == 1, "after the last key");
}

TEST(camera_motion)
{
	struct scene_camera c;
	memset(&c, 0, sizeof(c));
	c.position[2] = 4;
	c.target[1] = 1;
	c.up[1] = 1;
	c.fov_y_deg = 40;
	c.anim.kind = SCENE_ANIM_ORBIT;
	c.anim.axis[1] = 1;
	c.anim.speed = 0.5f;
	float p[3], g[3];
	scene_camera_at(&c, M_PI, p, g); /* a quarter turn: +z -> +x */
	CHECK_NEAR(p[0], 4, TOL);
	CHECK_NEAR(p[2], 0, TOL);
	CHECK_NEAR(g[1], 1, TOL); /* the target on the axis stays */
	c.anim.kind = SCENE_ANIM_SPIN; /* a pan: the camera stays, the target swings */
	c.target[1] = 0;
	c.target[2] = 3;
	scene_camera_at(&c, M_PI, p, g);
	CHECK_NEAR(p[2], 4, TOL);
	CHECK_NEAR(g[0], -1, TOL);
	CHECK_NEAR(g[2], 4, TOL);
}

TEST(parsed_animation)
{
	const char *text = "material m diffuse 1 1 1\nmesh b box\n"
			   "instance o b m translate 2 0 0\n"
			   "orbit o center 0 0 0 axis 0 1 0 speed 90 phase 0\n"
			   "instance p b m translate 0 1 0\n"
			   "key p 0 0 0 0\nkey p 2 4 0 0\n";
	arena *a = test_arena(1 << 20);
	struct scene s;
	CHECK(scene_parse(a, "a.scene", NULL, (const uint8_t *)text, strlen(text), &s) == 0, "parse");
	float m[16];
	/* 90 degrees a second: after 1 s a quarter turn, (2,0,0) -> (0,0,-2) */
	scene_instance_matrix(&s.instances[0], 1.0, m);
	CHECK_NEAR(m[12], 0, TOL);
	CHECK_NEAR(m[14], -2, TOL);
	/* frame 15 at 1/30 s and the frame before it */
	for (int k = 14; k <= 15; k++) {
		double t = k * s.time_step, ang = M_PI / 2 * t;
		scene_instance_matrix(&s.instances[0], t, m);
		CHECK_NEAR(m[12], 2 * cos(ang), TOL);
		CHECK_NEAR(m[14], -2 * sin(ang), TOL);
	}
	/* key positions add to the base translation */
	scene_instance_matrix(&s.instances[1], 1.0, m);
	CHECK_NEAR(m[12], 2, TOL);
	CHECK_NEAR(m[13], 1, 0);
}

int
main(void)
{
	RUN(orbit_matches_analytic);
	RUN(spin_matches_analytic);
	RUN(keyframes_exact_and_linear);
	RUN(camera_motion);
	RUN(parsed_animation);
	return test_summary("test_anim");
}
