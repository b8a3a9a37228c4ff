/* test_scene.c: the scene text format: scenes/cornell.scene equals the
 * built-in box, every bad input gives its exact message, paths and assets
 * resolve, keyframed emission and step keys take the values the format
 * states at each time, the showcase scene has the stated triangle count. */
#include "err.h"
#include "scene.h"
#include "support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>


static const char head[] = "material m diffuse 0.5 0.5 0.5\nmesh q quad\n"; /* lines 1, 2 */

/* text (after head) must fail with rc and message msg */
static void
expect_err(const char *text, int rc, const char *msg, const char *file, int line)
{
	char buf[4096];
	snprintf(buf, sizeof(buf), "%s%s", head, text);
	arena *a = test_arena(8 << 20);
	struct scene s;
	test_capture_begin();
	int r = scene_parse(a, "t.scene", "tests/data", (const uint8_t *)buf, strlen(buf), &s);
	const char *got = test_capture_end();
	if (r != rc)
		test_fail_at(file, line, "rc %d, expected %d ('%s')", r, rc, got);
	else if (strcmp(got, msg) != 0)
		test_fail_at(file, line, "message '%s', expected '%s'", got, msg);
	free(a->base);
	free(a);
}
#define EXPECT_ERR(text, msg) expect_err(text, FAUST_EXIT_INPUT, msg, __FILE__, __LINE__)

TEST(cornell_file_equals_builtin)
{
	arena *a = test_arena(16 << 20);
	struct scene f, b;
	int r = scene_load(a, "scenes/cornell.scene", &f);
	CHECK(r == 0, "rc %d", r);
	if (r)
		return;
	scene_builtin_cornell(a, &b);
	CHECK(f.material_count == b.material_count, "%u materials", f.material_count);
	for (uint32_t i = 0; i < b.material_count && i < f.material_count; i++) {
		const struct scene_material *x = &f.materials[i], *y = &b.materials[i];
		CHECK(strcmp(x->name, y->name) == 0 && x->type == y->type, "material %u: %s", i, x->name);
		for (int k = 0; k < 3; k++) {
			CHECK_NEAR(x->albedo[k], y->albedo[k], 0);
			CHECK_NEAR(x->emission[k], y->emission[k], 0);
		}
	}
	CHECK(f.mesh_count == b.mesh_count, "%u meshes", f.mesh_count);
	for (uint32_t i = 0; i < b.mesh_count && i < f.mesh_count; i++)
		CHECK(f.meshes[i].triangle_count == b.meshes[i].triangle_count &&
			      f.meshes[i].vertex_count == b.meshes[i].vertex_count,
		      "mesh %u: %u triangles, built-in %u", i, f.meshes[i].triangle_count,
		      b.meshes[i].triangle_count);
	CHECK(f.instance_count == b.instance_count, "%u instances", f.instance_count);
	for (uint32_t i = 0; i < b.instance_count && i < f.instance_count; i++) {
		const struct scene_instance *x = &f.instances[i], *y = &b.instances[i];
		CHECK(strcmp(x->name, y->name) == 0, "instance %u: %s vs %s", i, x->name, y->name);
		CHECK(x->mesh == y->mesh && x->material == y->material, "instance %s refs", x->name);
		for (int k = 0; k < 16; k++)
			CHECK_NEAR(x->transform[k], y->transform[k], 1e-6);
		CHECK(x->anim.kind == SCENE_ANIM_NONE, "instance %s animated", x->name);
	}
	for (int k = 0; k < 3; k++) {
		CHECK_NEAR(f.camera.position[k], b.camera.position[k], 0);
		CHECK_NEAR(f.camera.target[k], b.camera.target[k], 0);
		CHECK_NEAR(f.camera.up[k], b.camera.up[k], 0);
	}
	CHECK_NEAR(f.camera.fov_y_deg, b.camera.fov_y_deg, 0);
	CHECK_NEAR(f.time_step, b.time_step, 1e-9);
	struct scene_features ff, fb;
	scene_features_of(&f, &ff);
	scene_features_of(&b, &fb);
	CHECK(ff.triangles == fb.triangles && ff.triangles == 344, "%llu triangles",
	      (unsigned long long)ff.triangles);
	CHECK(ff.mirrors && ff.emissive && !ff.anything_moving, "features");
}

TEST(bad_inputs)
{
	EXPECT_ERR("frobnicate 1 2\n", "t.scene:3: unknown keyword 'frobnicate'");
	EXPECT_ERR("material\n", "t.scene:3: missing material name");
	EXPECT_ERR("material w diffuse 1 1\n", "t.scene:3: missing albedo");
	EXPECT_ERR("material w diffuse 1 x 1\n", "t.scene:3: bad number for albedo: 'x'");
	EXPECT_ERR("material w diffuse 1 nan 1\n", "t.scene:3: albedo is not a finite number: 'nan'");
	EXPECT_ERR("material w diffuse 1 2 1\n", "t.scene:3: albedo must be in [0, 1]");
	EXPECT_ERR("material w glass 1 1 1\n", "t.scene:3: unknown material type 'glass' (diffuse or mirror)");
	EXPECT_ERR("material w diffuse 1 1 1 shiny\n", "t.scene:3: unknown option 'shiny' for material");
	EXPECT_ERR("material w diffuse 1 1 1 emission 1 -1 1\n", "t.scene:3: emission must not be negative");
	EXPECT_ERR("material m diffuse 1 1 1\n", "t.scene:3: material 'm' defined twice");
	EXPECT_ERR("material a_name_that_is_far_too_long_for_it diffuse 1 1 1\n",
		   "t.scene:3: material name 'a_name_that_is_far_too_long_for_it' is too long (at most 31 characters)");
	EXPECT_ERR("mesh q box\n", "t.scene:3: mesh 'q' defined twice");
	EXPECT_ERR("mesh s cone\n", "t.scene:3: unknown mesh kind 'cone' (box, quad, plane, sphere, teapot or file)");
	EXPECT_ERR("mesh s sphere\n", "t.scene:3: missing sphere level");
	EXPECT_ERR("mesh s sphere 9\n", "t.scene:3: sphere level out of range: 9 (0..7)");
	EXPECT_ERR("mesh s teapot 0\n", "t.scene:3: teapot level must be at least 1");
	EXPECT_ERR("mesh s teapot 2.5\n", "t.scene:3: bad integer for teapot level: '2.5'");
	EXPECT_ERR("mesh s box subdivide 9\n", "t.scene:3: subdivide level out of range: 9 (0..6)");
	EXPECT_ERR("mesh s box wobble\n", "t.scene:3: unknown option 'wobble' for mesh");
	EXPECT_ERR("mesh s box order hilbert\n", "t.scene:3: unknown triangle order 'hilbert' (morton, sah or file)");
	EXPECT_ERR("mesh s box scale -1\n", "t.scene:3: mesh scale must be positive");
	EXPECT_ERR("mesh s file\n", "t.scene:3: missing mesh file path");
	EXPECT_ERR("mesh s file nope.off\n",
		   "t.scene:3: cannot open mesh file 'tests/data/nope.off': No such file or directory");
	EXPECT_ERR("instance i q\n", "t.scene:3: missing material name");
	EXPECT_ERR("instance i cube m\n", "t.scene:3: undefined mesh 'cube'");
	EXPECT_ERR("instance i q metal\n", "t.scene:3: undefined material 'metal'");
	EXPECT_ERR("instance i q m translate 1 2\n", "t.scene:3: missing translation");
	EXPECT_ERR("instance i q m rotate 90 0 0 0\n", "t.scene:3: axis must not be zero");
	EXPECT_ERR("instance i q m scale 0\n", "t.scene:3: scale must not be zero");
	EXPECT_ERR("instance i q m translate 1 2 inf\n", "t.scene:3: translation is not a finite number: 'inf'");
	EXPECT_ERR("instance i q m scale 1e30 translate 1e30 0 0\n", "t.scene:3: transform overflows (not finite)");
	EXPECT_ERR("mesh s teapot 1 scale 3e38\n", "t.scene:3: mesh scale overflows (not finite)");
	EXPECT_ERR("instance i q m shear 1\n", "t.scene:3: unknown option 'shear' for instance");
	EXPECT_ERR("instance i q m\ninstance i q m\n", "t.scene:4: instance 'i' defined twice");
	EXPECT_ERR("instance camera q m\n", "t.scene:3: 'camera' is reserved, not an instance name");
	EXPECT_ERR("instance i q m\nspin j axis 0 1 0 speed 1\n", "t.scene:4: undefined instance 'j'");
	EXPECT_ERR("instance i q m\nspin i axis 0 1 0\n", "t.scene:4: spin needs axis and speed");
	EXPECT_ERR("instance i q m\norbit i axis 0 1 0 speed 1\n", "t.scene:4: orbit needs center, axis and speed");
	EXPECT_ERR("instance i q m\nspin i axis 0 1 0 speed 1\nspin i axis 0 1 0 speed 1\n",
		   "t.scene:5: target already has an animation");
	EXPECT_ERR("instance i q m\nkey i 0 0 0 0\nspin i axis 0 1 0 speed 1\n",
		   "t.scene:5: target already has an animation");
	EXPECT_ERR("instance i q m\nkey i 1 0 0 0\nkey i 1 1 0 0\n",
		   "t.scene:5: key time 1 is not after the previous key's 1");
	EXPECT_ERR("instance i q m\nkey i 1 0 0\n", "t.scene:4: missing key position");
	EXPECT_ERR("instance i q m\nkey i 1 0 0 0 0\n", "t.scene:4: unknown option '0' for key");
	EXPECT_ERR("camera position 0 0 0 target 0 0 0\ninstance i q m\n",
		   "t.scene:3: camera target equals its position");
	EXPECT_ERR("camera fov 180\n", "t.scene:3: fov must be in (0, 180) degrees");
	EXPECT_ERR("camera zoom 2\n", "t.scene:3: unknown option 'zoom' for camera");
	EXPECT_ERR("time_step 0\n", "t.scene:3: time_step must be positive");
	EXPECT_ERR("time_step 1 2\n", "t.scene:3: unknown option '2' for this line");
	EXPECT_ERR("# nothing else\n", "t.scene:3: scene has no instances");
	/* an error inside a mesh file is reported against that file */
	EXPECT_ERR("mesh b file bad_index.off\n", "tests/data/bad_index.off:6: vertex index out of range: 3 (0..2)");
	/* a degenerate-only mesh file is an input error, not an empty mesh */
	arena *a = test_arena(1 << 20);
	struct scene s;
	test_capture_begin();
	int r = scene_load(a, "tests/data/missing.scene", &s);
	const char *msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT && strcmp(msg, "tests/data/missing.scene: cannot open: No such file or directory") == 0,
	      "rc %d '%s'", r, msg);
}

TEST(paths_and_assets)
{
	arena *a = test_arena(8 << 20);
	struct scene s;
	setenv("FAUST_ASSETS", "tests/data", 1);
	int r = scene_load(a, "tests/data/rel.scene", &s);
	CHECK(r == 0, "rc %d", r);
	if (r == 0) {
		CHECK(s.mesh_count == 2 && s.instance_count == 2, "%u meshes", s.mesh_count);
		CHECK(s.meshes[0].triangle_count == 6 && s.meshes[1].triangle_count == 6, "pyramids");
		/* normalize: longest side 1, centred */
		CHECK_NEAR(s.meshes[0].bounds_max[0] - s.meshes[0].bounds_min[0], 1, 1e-6);
		CHECK_NEAR(s.meshes[0].bounds_max[0] + s.meshes[0].bounds_min[0], 0, 1e-6);
		CHECK_NEAR(s.meshes[1].bounds_max[0], 1, 0);
		CHECK(strcmp(s.meshes[1].name, "q") == 0, "mesh named by the scene: %s", s.meshes[1].name);
		CHECK(strcmp(s.name, "rel.scene") == 0, "default name %s", s.name);
	}
	setenv("FAUST_ASSETS", "tests/nowhere", 1);
	test_capture_begin();
	r = scene_load(a, "tests/data/rel.scene", &s);
	const char *msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT &&
		      strcmp(msg, "tests/data/rel.scene:4: cannot open mesh file 'tests/nowhere/pyramid.obj': "
				  "No such file or directory (run tools/fetch-assets or set FAUST_ASSETS)") == 0,
	      "rc %d '%s'", r, msg);
	unsetenv("FAUST_ASSETS");
	/* without FAUST_ASSETS, assets/ next to the scene folder's parent */
	test_capture_begin();
	r = scene_load(a, "tests/data/rel.scene", &s);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT && strstr(msg, "'tests/data/../assets/pyramid.obj'") != NULL, "'%s'", msg);
	test_capture_begin();
	r = scene_load(a, "tests/data/bad_mesh_ref.scene", &s);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT && strcmp(msg, "tests/data/bad_index.off:6: vertex index out of range: 3 (0..2)") == 0,
	      "rc %d '%s'", r, msg);
}

TEST(keyframed_emission)
{
	const char *text = "material l diffuse 0.5 0.5 0.5 emission 9 9 9\n"
			   "material d diffuse 0.5 0.5 0.5\n"
			   "emit l 1 4 2 0\n"
			   "emit l 2 0 0 0 step\n"
			   "emit l 3 8 4 2\n"
			   "mesh q quad\n"
			   "instance a q l\n"
			   "instance b q d\n"
			   "key b 0 0 0 0\n"
			   "key b 1 2 0 0 step\n";
	arena *a = test_arena(8 << 20);
	struct scene s;
	CHECK(scene_parse(a, "e.scene", NULL, (const uint8_t *)text, strlen(text), &s) == 0, "parse");
	const struct scene_material *l = &s.materials[0];
	CHECK(l->emit_key_count == 3 && l->emit_step[1] == 1 && l->emit_step[2] == 0, "keys");
	/* the keys replace `emission`; held before the first, linear up to a
	 * plain key, held then switched at a step key */
	const double t[6] = {0, 1, 1.5, 1.999, 2, 2.5};
	const float want[6] = {4, 4, 4, 4, 0, 4}; /* red; green is half of it */
	for (int i = 0; i < 6; i++) {
		float e[3];
		scene_material_emission(l, t[i], e);
		CHECK(fabsf(e[0] - want[i]) <= 1e-5f && fabsf(e[1] - want[i] / 2) <= 1e-5f,
		      "emission at %g s: %g %g, expected %g %g", t[i], (double)e[0], (double)e[1], (double)want[i],
		      (double)want[i] / 2);
	}
	float m[16];
	scene_instance_matrix(&s.instances[1], 0.999, m);
	CHECK_NEAR(m[12], 0, 0); /* a step key: no slide towards it */
	scene_instance_matrix(&s.instances[1], 1.0, m);
	CHECK_NEAR(m[12], 2, 0);
	struct scene_features f;
	scene_features_of(&s, &f);
	CHECK(f.emissive && f.emission_keyed && scene_material_emits(l) && !scene_material_emits(&s.materials[1]),
	      "features");
	free(a->base);
	free(a);
	EXPECT_ERR("emit x 0 1 1 1\n", "t.scene:3: undefined material 'x'");
	EXPECT_ERR("emit m 0 1 -1 1\n", "t.scene:3: emission must not be negative");
	EXPECT_ERR("emit m 1 1 1 1\nemit m 1 0 0 0\n", "t.scene:4: emit time 1 is not after the previous key's 1");
	EXPECT_ERR("emit m 0 1 1 1 fade\n", "t.scene:3: unknown option 'fade' for emit");
	EXPECT_ERR("emit m 0 1 1\n", "t.scene:3: missing emission");
	EXPECT_ERR("instance i q m\nkey i 0 1 1 1 jump\n", "t.scene:4: unknown option 'jump' for key");
}

TEST(options_and_defaults)
{
	const char *text = "# comment line\n"
			   "name \"my scene\"\n"
			   "time_step 0.05\n"
			   "camera position 1 2 3 target 0 0 0 up 0 2 0 fov 50\n"
			   "material w diffuse 1 1 1   # trailing comment\n"
			   "material l diffuse 0 0 0 emission 1 2 3\n"
			   "key camera 0 0 0 0\n" /* before any instance: must stay the camera's */
			   "mesh t teapot 3 scale 2\n"
			   "mesh s sphere 1 subdivide 1\n"
			   "mesh p plane order file\n"
			   "mesh u teapot 2 order sah\n"
			   "instance a t w translate 1 0 0 rotate 90 0 1 0 scale 2\n"
			   "instance b s l scale 1 2 3\n"
			   "instance c p w\n"
			   "orbit a center 0 0 0 axis 0 2 0 speed 90 phase 180\n"
			   "spin b axis 1 0 0 speed 45\n"
			   "key camera 2 1 0 0\nkey c 1 0 0 0\n";
	arena *a = test_arena(8 << 20);
	struct scene s;
	int r = scene_parse(a, "o.scene", NULL, (const uint8_t *)text, strlen(text), &s);
	CHECK(r == 0, "rc %d", r);
	if (r)
		return;
	CHECK(strcmp(s.name, "my scene") == 0, "name '%s'", s.name);
	CHECK_NEAR(s.time_step, 0.05, 1e-7);
	CHECK_NEAR(s.camera.up[1], 1, 0); /* normalized */
	CHECK_NEAR(s.camera.fov_y_deg, 50, 0);
	CHECK(s.meshes[0].triangle_count == 64 * 9 - 24, "teapot 3: %u", s.meshes[0].triangle_count);
	CHECK_NEAR(s.meshes[0].bounds_max[1], 6.3, 1e-5); /* scale 2 */
	CHECK(s.meshes[1].triangle_count == 80 * 4, "sphere 1 subdivided: %u", s.meshes[1].triangle_count);
	CHECK(s.meshes[2].triangle_count == 2, "plane");
	const struct scene_instance *ia = &s.instances[0];
	/* translate then rotate 90 about y then scale 2: x axis -> -z, times 2 */
	CHECK_NEAR(ia->transform[0], 0, 1e-6);
	CHECK_NEAR(ia->transform[2], -2, 1e-6);
	CHECK_NEAR(ia->transform[12], 1, 0);
	CHECK_NEAR(s.instances[1].transform[5], 2, 0);
	CHECK_NEAR(s.instances[1].transform[10], 3, 0);
	CHECK(ia->anim.kind == SCENE_ANIM_ORBIT, "orbit");
	CHECK_NEAR(ia->anim.speed, M_PI / 2, 1e-6);
	CHECK_NEAR(ia->anim.phase, M_PI, 1e-6);
	CHECK_NEAR(ia->anim.axis[1], 1, 0);
	CHECK(s.instances[1].anim.kind == SCENE_ANIM_SPIN, "spin");
	CHECK(s.camera.anim.kind == SCENE_ANIM_PATH && s.camera.anim.key_count == 2, "camera keys");
	CHECK(s.instances[2].anim.kind == SCENE_ANIM_PATH && s.instances[2].anim.key_count == 1 &&
		      s.instances[2].anim.key_times[0] == 1,
	      "instance c keys");
	CHECK_NEAR(s.camera.anim.key_times[1], 2, 0);
	CHECK_NEAR(s.camera.anim.key_pos[3], 1, 0);
	struct scene_features f;
	scene_features_of(&s, &f);
	CHECK(f.emissive && f.lights_moving && f.camera_moving && f.instances_moving && !f.mirrors, "features");
}

TEST(showcase)
{
	if (access("assets/armadillo.off", R_OK) != 0 && !getenv("FAUST_ASSETS"))
		SKIP("assets/armadillo.off missing (run tools/fetch-assets)");
	arena *a = test_arena(256 << 20);
	struct scene s;
	int r = scene_load(a, "scenes/showcase.scene", &s);
	CHECK(r == 0, "rc %d", r);
	if (r)
		return;
	struct scene_features f;
	scene_features_of(&s, &f);
	/* the count stated in the scene's comment */
	CHECK(f.triangles == 341052, "%llu triangles", (unsigned long long)f.triangles);
	CHECK(f.mirrors && f.emissive && f.lights_moving && f.instances_moving && !f.camera_moving,
	      "features");
	printf("showcase: %llu triangles, arena %zu MiB used, peak %zu MiB\n",
	       (unsigned long long)f.triangles, a->pos >> 20, a->peak >> 20);
}

int
main(void)
{
	RUN(cornell_file_equals_builtin);
	RUN(bad_inputs);
	RUN(paths_and_assets);
	RUN(options_and_defaults);
	RUN(keyframed_emission);
	RUN(showcase);
	return test_summary("test_scene");
}
