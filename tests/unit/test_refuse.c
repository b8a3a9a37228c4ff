/* test_refuse: inputs that cannot render are refused (or, for a camera
 * looking along its up vector, given the documented fallback up), one
 * test per class, each with its exact message; binary junk is reported as
 * such, never echoed raw. */
#include "err.h"
#include "mesh_load.h"
#include "scene.h"
#include "support.h"

#include <cglm/cglm.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char room[] = "material m diffuse 0.5 0.5 0.5\nmesh q quad\ninstance floor q m scale 2\n";

/* parses room + extra; rc 0 fills s */
static int
parse(arena *a, const char *extra, struct scene *s, const char **msg)
{
	char buf[2048];
	snprintf(buf, sizeof(buf), "%s%s", room, extra);
	test_capture_begin();
	int r = scene_parse(a, "t.scene", ".", (const uint8_t *)buf, strlen(buf), s);
	*msg = test_capture_end();
	return r;
}

TEST(camera_along_up_takes_the_fallback)
{
	arena *a = test_arena(1 << 20);
	struct scene s;
	const char *msg;
	static const struct {
		const char *camera;
		float up[3];
	} cases[] = {
		{"camera position 0 3 0 target 0 0 0\n", {0, 0, -1}},         /* top-down, default up: -z on top */
		{"camera position 0 0 0 target 0 3 0\n", {0, 0, 1}},          /* looking up: +z on top */
		{"camera position 0 0 0 target 3 0 0 up 1 0 0\n", {0, 1, 0}}, /* along an explicit x up: up x z, negated */
		{"camera position 0 1 3 target 0 1 0\n", {0, 1, 0}},          /* an ordinary view keeps its up */
	};
	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		CHECK(parse(a, cases[i].camera, &s, &msg) == 0, "'%s': %s", cases[i].camera, msg);
		float pos[3], tgt[3], up[3];
		scene_camera_at(&s.camera, 0, pos, tgt);
		scene_camera_up(&s.camera, pos, tgt, up);
		CHECK(fabsf(up[0] - cases[i].up[0]) < 1e-6f && fabsf(up[1] - cases[i].up[1]) < 1e-6f &&
			      fabsf(up[2] - cases[i].up[2]) < 1e-6f,
		      "'%s': up (%g %g %g), want (%g %g %g)", cases[i].camera, up[0], up[1], up[2], cases[i].up[0],
		      cases[i].up[1], cases[i].up[2]);
		mat4 view;
		glm_lookat_rh(pos, tgt, up, view);
		for (int k = 0; k < 16; k++)
			CHECK(isfinite((&view[0][0])[k]), "'%s': view matrix not finite", cases[i].camera);
		CHECK(scene_check_motion(&s, 100) == 0, "'%s': refused", cases[i].camera);
	}
}

TEST(angles_checked_after_conversion)
{
	arena *a = test_arena(1 << 20);
	struct scene s;
	const char *msg;
	/* 3e38 degrees: finite in radians (5.2e36), though float 3e38 * pi is not */
	CHECK(parse(a, "spin floor axis 0 1 0 speed 3e38 phase -3e38\n", &s, &msg) == 0, "%s", msg);
	CHECK(isfinite(s.instances[0].anim.speed) && fabs(s.instances[0].anim.speed - 5.2359877e36) < 1e31,
	      "speed %g rad/s", (double)s.instances[0].anim.speed);
	CHECK(scene_check_motion(&s, 1e9) == 0, "a spinning floor refused");
	float m[16];
	scene_instance_matrix(&s.instances[0], 12345.678, m);
	for (int k = 0; k < 16; k++)
		CHECK(isfinite(m[k]), "matrix[%d] = %g at t = 12345.678", k, m[k]);
	CHECK(parse(a, "instance b q m rotate 3e38 0 1 0\n", &s, &msg) == 0, "rotate 3e38: %s", msg);
}

TEST(motion_not_finite_when_the_run_reaches_it)
{
	arena *a = test_arena(1 << 20);
	struct scene s;
	const char *msg;
	/* at t = 1 the key adds 3e38 to a base translation of 3e38 */
	CHECK(parse(a, "instance b q m translate 3e38 0 0\nkey b 0 0 0 0\nkey b 1 3e38 0 0\n", &s, &msg) == 0, "%s",
	      msg);
	CHECK(scene_check_motion(&s, 0) == 0, "refused at t = 0, where it is finite");
	test_capture_begin();
	int r = scene_check_motion(&s, 2);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT &&
		      strcmp(msg, "t.scene: instance 'b': its transform is not finite at time 2 s (the run reaches 2 s)") == 0,
	      "rc %d '%s'", r, msg);
	/* between keys: the midpoint (t = 1, 1.5e38 + 3e38) is checked too */
	CHECK(parse(a, "instance b q m translate 3e38 0 0\nkey b 0 0 0 0\nkey b 2 3e38 0 0\nkey b 4 0 0 0\n", &s, &msg) == 0,
	      "%s", msg);
	test_capture_begin();
	r = scene_check_motion(&s, 10);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT && strstr(msg, "not finite at time 1 s (the run reaches 10 s)"), "rc %d '%s'", r, msg);
	/* the camera: a path that takes it to infinity */
	CHECK(parse(a, "camera position 3e38 1 3 target 3e38 1 0\nkey camera 0 0 0 0\nkey camera 1 3e38 0 0\n", &s,
		    &msg) == 0, "%s", msg);
	test_capture_begin();
	r = scene_check_motion(&s, 1);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT && strcmp(msg, "t.scene: the camera's view is not finite at time 1 s (the run reaches 1 s)") == 0,
	      "rc %d '%s'", r, msg);
}

TEST(fov_too_small_for_a_pixel)
{
	arena *a = test_arena(1 << 20);
	struct scene s;
	const char *msg;
	CHECK(parse(a, "camera fov 0.001\n", &s, &msg) == 0, "%s", msg);
	/* 0.001 degrees = 1.75e-5 rad: 17 rows of 1.03e-6 pass, 18 rows of 9.7e-7 do not */
	CHECK(scene_check_fov(&s, 17) == 0, "17 rows refused");
	test_capture_begin();
	int r = scene_check_fov(&s, 18);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT &&
		      strcmp(msg, "t.scene: camera fov 0.001 degrees over 18 rows: a pixel covers 9.7e-07 rad, below the "
				  "1e-06 rad fp32 ray directions resolve (every pixel would see the same point): widen fov "
				  "or lower --size") == 0,
	      "rc %d '%s'", r, msg);
}

TEST(binary_junk_reported_not_echoed)
{
	arena *a = test_arena(1 << 20);
	struct scene s;
	char buf[256];
	int n = snprintf(buf, sizeof(buf), "%sinstance b q m scale 1", room);
	buf[n++] = '\0';
	n += snprintf(buf + n, sizeof(buf) - (size_t)n, " 2\n");
	test_capture_begin();
	int r = scene_parse(a, "t.scene", ".", (const uint8_t *)buf, (size_t)n, &s);
	const char *msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT && strcmp(msg, "t.scene:4: a NUL byte (column 23): binary data, not a text file") == 0,
	      "NUL in a scene line: %d '%s'", r, msg);
	struct scene_mesh m;
	static const uint8_t junk[] = "\x01\x02\x1b[31mjunk 1 2\n";
	test_capture_begin();
	r = mesh_parse_obj(a, "j.obj", junk, sizeof(junk) - 1, &m);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT && strcmp(msg, "j.obj:1: unknown OBJ keyword '\\x01\\x02\\x1b[31mjunk'") == 0,
	      "control bytes: %d '%s'", r, msg);
	static const uint8_t nul_obj[] = "v 0 0 0\n\0\x7f\x45LF";
	test_capture_begin();
	r = mesh_parse_obj(a, "j.obj", nul_obj, sizeof(nul_obj) - 1, &m);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT && strcmp(msg, "j.obj:2: a NUL byte (column 1): binary data, not a text file") == 0,
	      "NUL in an OBJ: %d '%s'", r, msg);
	test_capture_begin();
	r = mesh_parse_off(a, "j.off", nul_obj, sizeof(nul_obj) - 1, &m);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT && strcmp(msg, "j.off:2: a NUL byte (column 1): binary data, not a text file") == 0,
	      "NUL in an OFF: %d '%s'", r, msg);
}

int
main(void)
{
	RUN(camera_along_up_takes_the_fallback);
	RUN(angles_checked_after_conversion);
	RUN(motion_not_finite_when_the_run_reaches_it);
	RUN(fov_too_small_for_a_pixel);
	RUN(binary_junk_reported_not_echoed);
	return test_summary("test_refuse");
}
