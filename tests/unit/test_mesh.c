/* test_mesh.c: OFF/OBJ/PLY loaders, normals, teapot, Loop subdivision,
 * Morton order. */
#include "err.h"
#include "mesh_load.h"
#include "mesh_order.h"
#include "meshgen.h"
#include "subdivide.h"
#include "support.h"
#include "teapot.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>


typedef int (*parse_fn)(arena *, const char *, const uint8_t *, size_t, struct scene_mesh *);

/* Parses text, expects return code rc and exactly the message msg. */
static void
expect_err(parse_fn fn, const char *name, const char *text, size_t len, int rc, const char *msg,
	   const char *file, int line)
{
	arena *a = test_arena(1 << 20);
	struct scene_mesh m;
	test_capture_begin();
	int r = fn(a, name, (const uint8_t *)text, len, &m);
	const char *got = test_capture_end();
	if (r != rc)
		test_fail_at(file, line, "rc %d, expected %d (message '%s')", r, rc, got);
	else if (strcmp(got, msg) != 0)
		test_fail_at(file, line, "message '%s', expected '%s'", got, msg);
	if (a->pos != 0)
		test_fail_at(file, line, "arena not released after an error: %zu bytes", a->pos);
	free(a->base);
	free(a);
}
#define EXPECT_ERR(fn, name, text, rc, msg) \
	expect_err(fn, name, text, strlen(text), rc, msg, __FILE__, __LINE__)

/* ---- triangle sets by position, independent of vertex numbering ---- */
struct tri9 {
	float p[9];
};

static int
cmp9(const void *x, const void *y)
{
	const float *a = ((const struct tri9 *)x)->p, *b = ((const struct tri9 *)y)->p;
	for (int i = 0; i < 9; i++)
		if (a[i] != b[i])
			return a[i] < b[i] ? -1 : 1;
	return 0;
}

/* Each triangle rotated (winding kept) so its smallest corner comes first,
 * then the list sorted. */
static struct tri9 *
canon(const struct scene_mesh *m)
{
	struct tri9 *t = malloc(sizeof(*t) * m->triangle_count);
	for (uint32_t f = 0; f < m->triangle_count; f++) {
		float c[3][3];
		for (int j = 0; j < 3; j++)
			memcpy(c[j], &m->positions[m->indices[f * 3 + (uint32_t)j] * 3], sizeof(c[j]));
		int best = 0;
		for (int j = 1; j < 3; j++)
			if ((c[j][0] < c[best][0] ||
			     (c[j][0] == c[best][0] && (c[j][1] < c[best][1] ||
							(c[j][1] == c[best][1] && c[j][2] < c[best][2])))))
				best = j;
		for (int j = 0; j < 3; j++)
			memcpy(&t[f].p[j * 3], c[(best + j) % 3], sizeof(c[0]));
	}
	qsort(t, m->triangle_count, sizeof(*t), cmp9);
	return t;
}

static bool
same_triangles(const struct scene_mesh *a, const struct scene_mesh *b)
{
	if (a->triangle_count != b->triangle_count)
		return false;
	struct tri9 *x = canon(a), *y = canon(b);
	bool same = memcmp(x, y, sizeof(*x) * a->triangle_count) == 0;
	free(x);
	free(y);
	return same;
}

static void
check_normals(const struct scene_mesh *m, const char *file, int line)
{
	for (uint32_t v = 0; v < m->vertex_count; v++) {
		const float *n = &m->normals[v * 3];
		double l = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
		/* float rounding of three components: a few ulp */
		if (!(fabs(l - 1) <= 1e-6)) {
			test_fail_at(file, line, "normal %u has length %.9g", v, l);
			return;
		}
	}
	for (uint32_t i = 0; i < m->triangle_count * 3; i++)
		if (m->indices[i] >= m->vertex_count) {
			test_fail_at(file, line, "index %u out of range", i);
			return;
		}
}
#define CHECK_NORMALS(m) check_normals(m, __FILE__, __LINE__)

/* ---- loaders ---- */

TEST(loaders_agree)
{
	static const char *files[] = {"tests/data/pyramid.off", "tests/data/pyramid.obj",
				      "tests/data/pyramid_ascii.ply", "tests/data/pyramid_bin.ply"};
	arena *a = test_arena(1 << 20);
	struct scene_mesh m[4];
	for (int i = 0; i < 4; i++) {
		int r = mesh_load_file(a, files[i], &m[i]);
		CHECK(r == 0, "%s: rc %d", files[i], r);
		if (r)
			return;
		/* square base fanned into 2, four sides */
		CHECK(m[i].triangle_count == 6, "%s: %u triangles", files[i], m[i].triangle_count);
		CHECK(m[i].vertex_count == 5, "%s: %u vertices", files[i], m[i].vertex_count);
		CHECK_NORMALS(&m[i]);
		CHECK_NEAR(m[i].bounds_min[0], -1, 0);
		CHECK_NEAR(m[i].bounds_max[1], 1.5, 0);
	}
	for (int i = 1; i < 4; i++)
		CHECK(same_triangles(&m[0], &m[i]), "%s differs from %s", files[i], files[0]);
	/* the apex: area-weighted sum of four congruent sides points straight up */
	for (uint32_t v = 0; v < m[0].vertex_count; v++)
		if (m[0].positions[v * 3 + 1] == 1.5f) {
			CHECK_NEAR(m[0].normals[v * 3 + 1], 1, 1e-6);
			CHECK_NEAR(m[0].normals[v * 3], 0, 1e-6);
		}
}

TEST(obj_corner_normals)
{
	/* the same position with two normals gives two vertices; v//vn */
	const char *obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 2\nvn 0 -1 0\n"
			  "f 1//1 2//1 3//1\nf 1//2 4//2 2//2\n";
	arena *a = test_arena(1 << 20);
	struct scene_mesh m;
	int r = mesh_parse_obj(a, "c.obj", (const uint8_t *)obj, strlen(obj), &m);
	CHECK(r == 0, "rc %d", r);
	CHECK(m.vertex_count == 6, "%u vertices (six distinct (v, vn) pairs)", m.vertex_count);
	CHECK_NORMALS(&m);
	/* file normals are normalized, not recomputed */
	CHECK_NEAR(m.normals[2], 1, 0);
}

TEST(normals_area_weighted)
{
	/* vertex 0 shared by a 2x2 right triangle in z=0 (area 2, normal +z) and
	 * a 1x1 one in x=0 (area 0.5, normal +x): n ~ (0.5, 0, 2) */
	const char *off = "OFF\n5 2 0\n0 0 0\n2 0 0\n0 2 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 3 4\n";
	arena *a = test_arena(1 << 20);
	struct scene_mesh m;
	CHECK(mesh_parse_off(a, "w.off", (const uint8_t *)off, strlen(off), &m) == 0, "parse");
	double l = sqrt(0.25 + 4);
	CHECK_NEAR(m.normals[0], 0.5 / l, 1e-6);
	CHECK_NEAR(m.normals[1], 0, 1e-6);
	CHECK_NEAR(m.normals[2], 2 / l, 1e-6);
	CHECK_NORMALS(&m);
}

TEST(normals_cancelled_fall_back)
{
	/* a triangle and its reverse: every vertex sum is zero -> the face normal
	 * of the first face; given zero normals (PLY) are recomputed */
	const char *off = "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n";
	arena *a = test_arena(1 << 20);
	struct scene_mesh m;
	CHECK(mesh_parse_off(a, "c.off", (const uint8_t *)off, strlen(off), &m) == 0, "parse");
	CHECK_NORMALS(&m);
	CHECK_NEAR(m.normals[2], 1, 0);
	const char *ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
			  "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
			  "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
			  "0 0 0 0 0 0\n1 0 0 0 0 0\n0 1 0 0 0 5\n3 0 1 2\n";
	CHECK(mesh_parse_ply(a, "z.ply", (const uint8_t *)ply, strlen(ply), &m) == 0, "parse ply");
	CHECK_NORMALS(&m);
	for (int v = 0; v < 3; v++)
		CHECK_NEAR(m.normals[v * 3 + 2], 1, 0);
}

TEST(degenerate_dropped_with_warning)
{
	/* one good triangle, one with a repeated index, one with collinear corners */
	const char *off = "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n2 0 0\n3 0 1 2\n3 0 0 1\n3 0 1 3\n";
	arena *a = test_arena(1 << 20);
	struct scene_mesh m;
	test_capture_begin();
	int r = mesh_parse_off(a, "d.off", (const uint8_t *)off, strlen(off), &m);
	const char *msg = test_capture_end();
	CHECK(r == 0, "rc %d", r);
	CHECK(strcmp(msg, "d.off: warning: dropped 2 degenerate triangles") == 0, "'%s'", msg);
	CHECK(m.triangle_count == 1, "%u", m.triangle_count);
	CHECK_NORMALS(&m);
	EXPECT_ERR(mesh_parse_off, "d.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n", FAUST_EXIT_INPUT,
		   "d.off: mesh has no triangles (1 degenerate dropped)");
}

TEST(off_bad_inputs)
{
	const int I = FAUST_EXIT_INPUT;
	EXPECT_ERR(mesh_parse_off, "t.off", "", I, "t.off:1: not an OFF file (first word must be OFF)");
	EXPECT_ERR(mesh_parse_off, "t.off", "PLY\n", I, "t.off:1: not an OFF file (first word must be OFF)");
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n", I, "t.off:1: missing vertex and face counts");
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n3\n", I, "t.off:2: missing face count");
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n0 0 0\n", I, "t.off:2: mesh has no triangles");
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", I,
		   "t.off:6: vertex index out of range: 5 (0..2)");
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n", I,
		   "t.off:6: vertex index out of range: -1 (0..2)");
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", I,
		   "t.off:4: coordinate is not a finite number: 'nan'");
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n3 1 0\n0 0 0\n1 1e39 0\n0 1 0\n3 0 1 2\n", I,
		   "t.off:4: coordinate is not a finite number: '1e39'");
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n3 1 0\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n", I,
		   "t.off:4: coordinate is not a finite number: 'inf'");
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n", I,
		   "t.off:4: bad number for coordinate: 'x'");
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", I,
		   "t.off:4: missing coordinate");
	/* (comment lines pad the file past the header's size check) */
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n# padding padding\n", I,
		   "t.off:5: file ends after 2 of 3 vertices");
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", I,
		   "t.off:6: face with 2 vertices (at least 3)");
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", I,
		   "t.off:6: face has 3 of its 4 indices");
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n# padding\n", I,
		   "t.off:7: file ends after 1 of 2 faces");
	/* absurd counts are refused before anything is allocated */
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n2147483648 1 0\n", I,
		   "t.off:2: vertex count out of range: 2147483648 (0..1073741823)");
	EXPECT_ERR(mesh_parse_off, "t.off", "OFF\n1000000 1 0\n0 0 0\n", I,
		   "t.off:2: header claims 1000000 vertices and 1 faces but only 7 bytes follow");
	/* a number token too long to be one */
	char big[200] = "OFF\n3 1 0\n0 0 ";
	memset(big + strlen(big), '1', 100);
	strcat(big, "\n");
	EXPECT_ERR(mesh_parse_off, "t.off", big, I,
		   "t.off:3: bad number for coordinate: '1111111111111111111111111111111111111111'");
}

TEST(obj_bad_inputs)
{
	const int I = FAUST_EXIT_INPUT;
	EXPECT_ERR(mesh_parse_obj, "t.obj", "", I, "t.obj: mesh has no triangles");
	EXPECT_ERR(mesh_parse_obj, "t.obj", "v 0 0 0\nfoo 1\n", I, "t.obj:2: unknown OBJ keyword 'foo'");
	EXPECT_ERR(mesh_parse_obj, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", I,
		   "t.obj:4: vertex index 9 out of range (3 defined)");
	EXPECT_ERR(mesh_parse_obj, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", I,
		   "t.obj:4: vertex index 0 out of range (3 defined)");
	EXPECT_ERR(mesh_parse_obj, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n", I,
		   "t.obj:4: vertex index -4 out of range (3 defined)");
	/* a face may use only vertices defined above it */
	EXPECT_ERR(mesh_parse_obj, "t.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n", I,
		   "t.obj:3: vertex index 3 out of range (2 defined)");
	EXPECT_ERR(mesh_parse_obj, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//2 2 3\n", I,
		   "t.obj:4: normal index 2 out of range (0 defined)");
	EXPECT_ERR(mesh_parse_obj, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/x 2 3/1/1/1\n", I,
		   "t.obj:4: bad face corner '3/1/1/1'");
	EXPECT_ERR(mesh_parse_obj, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf a 2 3\n", I,
		   "t.obj:4: bad index in face corner 'a'");
	EXPECT_ERR(mesh_parse_obj, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", I,
		   "t.obj:4: face with 2 vertices (at least 3)");
	EXPECT_ERR(mesh_parse_obj, "t.obj", "v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", I,
		   "t.obj:1: missing vertex coordinate");
	EXPECT_ERR(mesh_parse_obj, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 NaN 0\nf 1 2 3\n", I,
		   "t.obj:3: vertex coordinate is not a finite number: 'NaN'");
}

static const char ply_head[] = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
			       "property float x\nproperty float y\nproperty float z\n"
			       "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

TEST(ply_bad_inputs)
{
	const int I = FAUST_EXIT_INPUT;
	EXPECT_ERR(mesh_parse_ply, "t.ply", "", I, "t.ply:1: not a PLY file (first line must be 'ply')");
	EXPECT_ERR(mesh_parse_ply, "t.ply", "ply\nformat ascii 1.0\n", I, "t.ply:2: header has no end_header");
	EXPECT_ERR(mesh_parse_ply, "t.ply", "ply\nformat binary_big_endian 1.0\nend_header\n", I,
		   "t.ply:2: unsupported PLY format 'binary_big_endian'");
	EXPECT_ERR(mesh_parse_ply, "t.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n", I,
		   "t.ply:4: unknown property type 'quad'");
	EXPECT_ERR(mesh_parse_ply, "t.ply", "ply\nformat ascii 1.0\nwhat\nend_header\n", I,
		   "t.ply:3: unknown PLY header keyword 'what'");
	EXPECT_ERR(mesh_parse_ply, "t.ply",
		   "ply\nformat binary_little_endian 1.0\nelement vertex 2147483648\nproperty float x\n"
		   "property float y\nproperty float z\nend_header\n\1\2\3\4",
		   I, "t.ply:7: header claims 2147483648 vertex elements but only 4 bytes follow");
	EXPECT_ERR(mesh_parse_ply, "t.ply",
		   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
		   "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0\n1 0\n0 1\n3 0 1 2\n",
		   I, "t.ply:8: vertex element has no x, y and z");
	EXPECT_ERR(mesh_parse_ply, "t.ply",
		   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
		   "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
		   I, "t.ply:13: vertex index out of range");
	EXPECT_ERR(mesh_parse_ply, "t.ply",
		   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
		   "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n",
		   I, "t.ply:11: y is not a finite number: 'nan'");
	/* found by fuzzing: a list count too large for its uchar type */
	EXPECT_ERR(mesh_parse_ply, "t.ply",
		   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
		   "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3444444444444444444444444 0 1 2\n",
		   I, "t.ply:13: face size out of range for its type: '3444444444444444444444444'");

	/* binary: build 3 vertices + 1 face, then cut and corrupt it */
	uint8_t buf[512];
	size_t h = strlen(ply_head);
	memcpy(buf, ply_head, h);
	float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
	memcpy(buf + h, v, sizeof(v));
	uint8_t face[13] = {3, 0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0};
	memcpy(buf + h + 36, face, sizeof(face));
	size_t n = h + 36 + 13;
	arena *a = test_arena(1 << 20);
	struct scene_mesh m;
	CHECK(mesh_parse_ply(a, "b.ply", buf, n, &m) == 0 && m.triangle_count == 1, "whole file parses");
	char want[128];
	/* cut inside the face's last index: that index starts at h + 36 + 9 */
	snprintf(want, sizeof(want), "b.ply: byte offset %zu: file truncated in vertex index", h + 36 + 9);
	expect_err(mesh_parse_ply, "b.ply", (const char *)buf, n - 2, I, want, __FILE__, __LINE__);
	snprintf(want, sizeof(want), "b.ply: byte offset %zu: file truncated in vertex index", h + 36 + 5);
	expect_err(mesh_parse_ply, "b.ply", (const char *)buf, h + 36 + 7, I, want, __FILE__, __LINE__);
	/* too short for its header's counts: refused before parsing */
	snprintf(want, sizeof(want), "b.ply:9: header claims 3 vertex elements but only 34 bytes follow");
	expect_err(mesh_parse_ply, "b.ply", (const char *)buf, h + 34, I, want, __FILE__, __LINE__);
	buf[h + 36 + 9] = 7; /* index 7 of 3 */
	snprintf(want, sizeof(want), "b.ply: byte offset %zu: vertex index out of range", h + 36 + 13);
	expect_err(mesh_parse_ply, "b.ply", (const char *)buf, n, I, want, __FILE__, __LINE__);
	buf[h + 36 + 9] = 2;
	float nan = NAN;
	memcpy(buf + h + 16, &nan, 4); /* vertex 1's y */
	snprintf(want, sizeof(want), "b.ply: byte offset %zu: vertex coordinate is not finite", h + 20);
	expect_err(mesh_parse_ply, "b.ply", (const char *)buf, n, I, want, __FILE__, __LINE__);
}

TEST(files_bad)
{
	arena *a = test_arena(1 << 20);
	struct scene_mesh m;
	test_capture_begin();
	int r = mesh_load_file(a, "tests/data/nope.off", &m);
	const char *msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT, "rc %d", r);
	CHECK(strcmp(msg, "tests/data/nope.off: cannot open: No such file or directory") == 0, "'%s'", msg);
	test_capture_begin();
	r = mesh_load_file(a, "tests/data/bad_index.off", &m);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT && strcmp(msg, "tests/data/bad_index.off:6: vertex index out of range: 3 (0..2)") == 0,
	      "rc %d '%s'", r, msg);
	test_capture_begin();
	r = mesh_load_file(a, "tests/data/truncated.ply", &m);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT && strncmp(msg, "tests/data/truncated.ply: byte offset ", 38) == 0,
	      "rc %d '%s'", r, msg);
	test_capture_begin();
	r = mesh_load_file(a, "tests/data/huge.ply", &m);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT &&
		      strcmp(msg, "tests/data/huge.ply:9: header claims 2147483648 vertex elements but only 4 bytes follow") == 0,
	      "rc %d '%s'", r, msg);
	test_capture_begin();
	r = mesh_load_file(a, "tests/data/nan.obj", &m);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT &&
		      strcmp(msg, "tests/data/nan.obj:3: vertex coordinate is not a finite number: 'NaN'") == 0,
	      "rc %d '%s'", r, msg);
	test_capture_begin();
	r = mesh_load_file(a, "tests/data/rel.scene", &m);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT &&
		      strcmp(msg, "tests/data/rel.scene: unknown mesh format (want .off, .obj or .ply)") == 0,
	      "rc %d '%s'", r, msg);
	/* a FIFO must not block the open; a folder is not a mesh */
	char fifo[64];
	snprintf(fifo, sizeof(fifo), "/tmp/faust-test-%d.off", (int)getpid());
	if (mkfifo(fifo, 0600) == 0) {
		test_capture_begin();
		r = mesh_load_file(a, fifo, &m);
		msg = test_capture_end();
		unlink(fifo);
		CHECK(r == FAUST_EXIT_INPUT && strstr(msg, ": not a regular file") != NULL, "rc %d '%s'", r, msg);
	}
	test_capture_begin();
	r = mesh_read_file(a, "tests/data", &(uint8_t *){0}, &(size_t){0});
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT && strcmp(msg, "tests/data: not a regular file") == 0, "rc %d '%s'", r, msg);
	CHECK(a->pos == 0, "arena not released: %zu", a->pos);
	/* a file larger than what the arena has left */
	arena *small = test_arena(256);
	test_capture_begin();
	r = mesh_load_file(small, "tests/data/pyramid_bin.ply", &m);
	msg = test_capture_end();
	CHECK(r == FAUST_EXIT_MEMORY &&
		      strcmp(msg, "tests/data/pyramid_bin.ply: file is 649 bytes, arena 'test' has 256 left; "
				  "raise it with --arena-mib") == 0,
	      "rc %d '%s'", r, msg);
}

TEST(arena_holds_only_the_mesh)
{
	/* after a load the arena holds the three arrays (plus alignment), not
	 * the file bytes or tables */
	arena *a = test_arena(1 << 20);
	struct scene_mesh m;
	CHECK(mesh_load_file(a, "tests/data/pyramid.obj", &m) == 0, "load");
	size_t arrays = 5 * 12 * 2 + 6 * 12;
	CHECK(a->pos <= arrays + 3 * 16, "arena holds %zu bytes for %zu of arrays", a->pos, arrays);
	CHECK(a->peak > a->pos, "scratch was used and released");
}

/* ---- teapot ---- */

static int
cmp(const void *x, const void *y)
{
	uint64_t a = *(const uint64_t *)x, b = *(const uint64_t *)y;
	return a < b ? -1 : a > b;
}

TEST(teapot_counts)
{
	arena *a = test_arena(64 << 20);
	static const uint32_t levels[] = {1, 2, 3, 4, 8, 16};
	for (size_t i = 0; i < ARRAY_SIZE(levels); i++) {
		uint32_t n = levels[i];
		arena_temp t = arena_temp_begin(a);
		struct scene_mesh m;
		CHECK(teapot_generate(a, &m, n) == 0, "level %u", n);
		/* 32 patches x 2n^2, less n collapsed triangles at each of the 8
		 * patches that meet at the lid and bottom poles; at level 1 the
		 * two spout-tip patches' corners are collinear too (4 more) */
		uint32_t want = 64 * n * n - 8 * n - (n == 1 ? 4 : 0);
		CHECK(m.triangle_count == want, "level %u: %u triangles, want %u", n, m.triangle_count, want);
		CHECK(m.vertex_count < 32 * (n + 1) * (n + 1), "level %u: welded", n);
		CHECK_NORMALS(&m);
		CHECK_NEAR(m.bounds_min[1], 0, 1e-6);
		CHECK_NEAR(m.bounds_max[1], 3.15, 1e-6);
		arena_temp_end(t);
	}
	test_capture_begin();
	int r = teapot_generate(a, &(struct scene_mesh){0}, 0);
	const char *msg = test_capture_end();
	CHECK(r == FAUST_EXIT_INPUT && strcmp(msg, "faust: teapot level 0 out of range (1..128)") == 0,
	      "rc %d '%s'", r, msg);
}

TEST(teapot_welded_and_outward)
{
	arena *a = test_arena(64 << 20);
	struct scene_mesh m;
	uint32_t n = 8;
	CHECK(teapot_generate(a, &m, n) == 0, "generate");
	/* body (y in [0.3, 2.2], away from handle and spout at z = 0): normals
	 * point away from the y axis */
	uint32_t body = 0, out = 0;
	for (uint32_t v = 0; v < m.vertex_count; v++) {
		const float *p = &m.positions[v * 3], *nn = &m.normals[v * 3];
		if (p[1] < 0.3f || p[1] > 2.2f || fabsf(p[2]) < 0.5f)
			continue;
		body++;
		out += p[0] * nn[0] + p[2] * nn[2] > 0;
	}
	CHECK(body > 50 && out == body, "%u of %u body normals point outward", out, body);
	/* seams welded: the rim+body+bottom shell has no open edge except the
	 * rim's top; count edges used once */
	uint64_t e1 = 0;
	uint32_t nt = m.triangle_count;
	uint64_t *keys = malloc(sizeof(uint64_t) * nt * 3);
	for (uint32_t f = 0; f < nt; f++)
		for (int j = 0; j < 3; j++) {
			uint64_t x = m.indices[f * 3 + (uint32_t)j], y = m.indices[f * 3 + (uint32_t)(j + 1) % 3];
			keys[f * 3 + (uint32_t)j] = x < y ? (x << 32 | y) : (y << 32 | x);
		}
	qsort(keys, (size_t)nt * 3, sizeof(uint64_t), cmp);
	for (size_t i = 0; i < (size_t)nt * 3;) {
		size_t j = i;
		while (j < (size_t)nt * 3 && keys[j] == keys[i])
			j++;
		e1 += j - i == 1;
		i = j;
	}
	free(keys);
	/* open loops: rim top (4 patches), lid rim (4), handle ends (2 x 2
	 * patches), spout ends (2 x 2): 4n + 4n + 8n + 8n edges at most */
	CHECK(e1 <= 24 * n, "%llu edges used once", (unsigned long long)e1);
}

/* ---- Loop subdivision ---- */

static double
max_edge(const struct scene_mesh *m)
{
	double e = 0;
	for (uint32_t f = 0; f < m->triangle_count; f++)
		for (int j = 0; j < 3; j++) {
			const float *p = &m->positions[m->indices[f * 3 + (uint32_t)j] * 3];
			const float *q = &m->positions[m->indices[f * 3 + (uint32_t)(j + 1) % 3] * 3];
			double d = sqrt(pow(p[0] - q[0], 2) + pow(p[1] - q[1], 2) + pow(p[2] - q[2], 2));
			e = fmax(e, d);
		}
	return e;
}

TEST(loop_counts_and_sphere)
{
	arena *a = test_arena(64 << 20);
	struct scene_mesh s, d1, d2;
	meshgen_sphere(a, &s, 2); /* 320 triangles, 162 vertices, 480 edges */
	CHECK(subdivide_loop(a, "s", &s, 1, &d1) == 0, "one level");
	CHECK(d1.vertex_count == 162 + 480 && d1.triangle_count == 4 * 320, "V'=%u F'=%u",
	      d1.vertex_count, d1.triangle_count);
	CHECK(subdivide_loop(a, "s", &s, 2, &d2) == 0, "two levels");
	CHECK(d2.vertex_count == 642 + 1920 && d2.triangle_count == 16 * 320, "V''=%u F''=%u",
	      d2.vertex_count, d2.triangle_count);
	CHECK_NORMALS(&d1);
	CHECK_NORMALS(&d2);
	/* Every new point is a convex combination (positive Loop weights) of
	 * points on the unit sphere no farther apart than d = 2e (e = longest
	 * input edge: two edges via the shared vertex). For x_i on the sphere
	 * x_i.x_j = 1 - |x_i - x_j|^2 / 2, so |p|^2 >= 1 - d^2 / 2: the
	 * subdivided sphere stays within [sqrt(1 - 2e^2), 1]. After two levels
	 * the stencils span d = 4e... but level 2 starts from level 1's points,
	 * which are off the sphere; use the convex bound |p| <= 1 only, and
	 * check the surface got smoother: the radius spread shrinks. */
	double e = max_edge(&s);
	double lo = sqrt(1 - 2 * e * e);
	double rmin = 2, rmax = 0;
	for (uint32_t v = 0; v < d1.vertex_count; v++) {
		const float *p = &d1.positions[v * 3];
		double r = sqrt((double)p[0] * p[0] + (double)p[1] * p[1] + (double)p[2] * p[2]);
		rmin = fmin(rmin, r);
		rmax = fmax(rmax, r);
	}
	CHECK(rmin >= lo && rmax <= 1 + 1e-6, "radius in [%.6f, %.6f], bound [%.6f, 1]", rmin, rmax, lo);
	/* Convergence: the original vertices keep their indices (they come
	 * first) and move less at each level; their displacement is the
	 * discrete Laplacian, ~ h^2 curvature, so it falls about 4x per level
	 * as edges halve. Asking for 2x leaves room for the first levels. */
	struct scene_mesh d3;
	CHECK(subdivide_loop(a, "s", &s, 3, &d3) == 0, "three levels");
	double m12 = 0, m23 = 0;
	for (uint32_t v = 0; v < s.vertex_count; v++) {
		double x = 0, y = 0;
		for (uint32_t k = 0; k < 3; k++) {
			x += pow(d2.positions[v * 3 + k] - d1.positions[v * 3 + k], 2);
			y += pow(d3.positions[v * 3 + k] - d2.positions[v * 3 + k], 2);
		}
		m12 = fmax(m12, sqrt(x));
		m23 = fmax(m23, sqrt(y));
	}
	CHECK(m23 < 0.5 * m12 && m12 > 0, "vertex motion %.3g at level 3, %.3g at level 2", m23, m12);
	for (uint32_t v = 0; v < d3.vertex_count; v++) {
		const float *p = &d3.positions[v * 3];
		CHECK(sqrt((double)p[0] * p[0] + (double)p[1] * p[1] + (double)p[2] * p[2]) <= 1 + 1e-6,
		      "vertex %u outside the unit ball", v);
	}
}

TEST(loop_boundary)
{
	arena *a = test_arena(1 << 20);
	struct scene_mesh q, d;
	meshgen_quad(a, &q); /* 4 vertices, 2 triangles, 5 edges (4 on the boundary) */
	CHECK(subdivide_loop(a, "q", &q, 1, &d) == 0, "subdivide");
	CHECK(d.vertex_count == 9 && d.triangle_count == 8, "V'=%u F'=%u", d.vertex_count, d.triangle_count);
	for (uint32_t v = 0; v < d.vertex_count; v++)
		CHECK(d.positions[v * 3 + 1] == 0, "vertex %u left the plane", v);
	/* corner (-0.5, -0.5): 3/4 v + 1/8 (two boundary neighbours) */
	bool found = false;
	for (uint32_t v = 0; v < d.vertex_count; v++)
		found |= d.positions[v * 3] == -0.375f && d.positions[v * 3 + 2] == -0.375f;
	CHECK(found, "boundary corner rule");
	/* boundary edge midpoint (0, -0.5) stays a midpoint */
	found = false;
	for (uint32_t v = 0; v < d.vertex_count; v++)
		found |= d.positions[v * 3] == 0 && d.positions[v * 3 + 2] == -0.5f;
	CHECK(found, "boundary edge rule");
}

/* ---- Morton order ---- */

/* vertices numbered by first use, all used */
static bool
first_use_order(const struct scene_mesh *m)
{
	uint32_t next = 0;
	for (uint32_t i = 0; i < m->triangle_count * 3; i++) {
		if (m->indices[i] > next)
			return false;
		if (m->indices[i] == next)
			next++;
	}
	return next == m->vertex_count;
}

/* What the order buys a BVH builder that keeps input order: group 4
 * consecutive triangles per node, level by level, and sum node surface
 * areas relative to the root (the SAH cost of that tree, traversal only). */
static double
order_cost(const struct scene_mesh *m)
{
	uint32_t n = m->triangle_count;
	float(*b)[6] = malloc(sizeof(*b) * n);
	for (uint32_t t = 0; t < n; t++) {
		for (int k = 0; k < 3; k++) {
			b[t][k] = INFINITY;
			b[t][k + 3] = -INFINITY;
		}
		for (int j = 0; j < 3; j++)
			for (int k = 0; k < 3; k++) {
				float x = m->positions[m->indices[t * 3 + (uint32_t)j] * 3 + (uint32_t)k];
				b[t][k] = fminf(b[t][k], x);
				b[t][k + 3] = fmaxf(b[t][k + 3], x);
			}
	}
	double sum = 0, root = 0;
	while (n > 1) {
		uint32_t out = 0;
		for (uint32_t i = 0; i < n; i += 4) {
			float u[6];
			memcpy(u, b[i], sizeof(u));
			for (uint32_t j = i + 1; j < i + 4 && j < n; j++)
				for (int k = 0; k < 3; k++) {
					u[k] = fminf(u[k], b[j][k]);
					u[k + 3] = fmaxf(u[k + 3], b[j][k + 3]);
				}
			double dx = u[3] - u[0], dy = u[4] - u[1], dz = u[5] - u[2];
			root = dx * dy + dy * dz + dz * dx;
			sum += root;
			memcpy(b[out++], u, sizeof(u));
		}
		n = out;
	}
	free(b);
	return sum / root;
}

TEST(order_lowers_tree_cost)
{
	/* a teapot shuffled into a bad order, then each ordering */
	arena *a = test_arena(64 << 20);
	struct scene_mesh m;
	CHECK(teapot_generate(a, &m, 16) == 0, "teapot");
	srand(7);
	for (uint32_t i = m.triangle_count - 1; i > 0; i--) {
		uint32_t j = (uint32_t)rand() % (i + 1), t[3];
		memcpy(t, &m.indices[i * 3], sizeof(t));
		memcpy(&m.indices[i * 3], &m.indices[j * 3], sizeof(t));
		memcpy(&m.indices[j * 3], t, sizeof(t));
	}
	double shuffled = order_cost(&m);
	CHECK(mesh_order_morton(a, &m) == 0, "morton");
	double morton = order_cost(&m);
	CHECK(mesh_order_sah(a, &m) == 0, "sah");
	double sah = order_cost(&m);
	/* measured: shuffled ~2100, Morton ~33, SAH leaves ~26 (16k triangles);
	 * a broken key or sort stays near the shuffled cost */
	CHECK(morton * 10 < shuffled, "Morton cost %.1f vs shuffled %.1f", morton, shuffled);
	CHECK(sah * 10 < shuffled, "SAH cost %.1f vs shuffled %.1f", sah, shuffled);
	printf("order cost (teapot 16): shuffled %.1f, Morton %.1f, SAH leaves %.1f\n", shuffled, morton, sah);
}

TEST(sah_order_same_triangles)
{
	arena *a = test_arena(64 << 20);
	struct scene_mesh m, copy;
	CHECK(teapot_generate(a, &m, 6) == 0, "teapot");
	copy = m;
	copy.positions = malloc(sizeof(float) * 3 * m.vertex_count);
	copy.indices = malloc(sizeof(uint32_t) * 3 * m.triangle_count);
	memcpy(copy.positions, m.positions, sizeof(float) * 3 * m.vertex_count);
	memcpy(copy.indices, m.indices, sizeof(uint32_t) * 3 * m.triangle_count);
	size_t before = a->pos;
	CHECK(mesh_order_sah(a, &m) == 0, "order");
	CHECK(a->pos == before, "scratch released");
	CHECK(same_triangles(&m, &copy), "same set of triangles (winding kept)");
	CHECK(first_use_order(&m), "vertices not in first-use order");
	CHECK_NORMALS(&m);
	free(copy.positions);
	free(copy.indices);
}

TEST(morton_same_triangles)
{
	CHECK(mesh_order_spread10(0x3FF) == 0x09249249u, "spread");
	CHECK(mesh_order_spread10(5) == 0x41u, "spread 5 = %x", mesh_order_spread10(5));
	arena *a = test_arena(64 << 20);
	struct scene_mesh m, copy;
	CHECK(teapot_generate(a, &m, 6) == 0, "teapot");
	copy = m;
	copy.positions = malloc(sizeof(float) * 3 * m.vertex_count);
	copy.indices = malloc(sizeof(uint32_t) * 3 * m.triangle_count);
	memcpy(copy.positions, m.positions, sizeof(float) * 3 * m.vertex_count);
	memcpy(copy.indices, m.indices, sizeof(uint32_t) * 3 * m.triangle_count);
	size_t before = a->pos;
	CHECK(mesh_order_morton(a, &m) == 0, "order");
	CHECK(a->pos == before, "scratch released");
	CHECK(same_triangles(&m, &copy), "same set of triangles (winding kept)");
	CHECK_NORMALS(&m);
	/* codes non-decreasing along the new order; vertices numbered by first use */
	float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
	for (uint32_t f = 0; f < m.triangle_count; f++)
		for (uint32_t k = 0; k < 3; k++) {
			const uint32_t *t = &m.indices[f * 3];
			float c = (m.positions[t[0] * 3 + k] + m.positions[t[1] * 3 + k] + m.positions[t[2] * 3 + k]) / 3.0f;
			lo[k] = fminf(lo[k], c);
			hi[k] = fmaxf(hi[k], c);
		}
	uint32_t prev = 0, next_new = 0;
	bool sorted = true, first_use = true;
	for (uint32_t f = 0; f < m.triangle_count; f++) {
		const uint32_t *t = &m.indices[f * 3];
		uint32_t code = 0;
		for (uint32_t k = 0; k < 3; k++) {
			float c = (m.positions[t[0] * 3 + k] + m.positions[t[1] * 3 + k] + m.positions[t[2] * 3 + k]) / 3.0f;
			float x = (c - lo[k]) / (hi[k] - lo[k]);
			uint32_t q = x > 0 ? (x >= 1 ? 1023u : (uint32_t)(x * 1023.0f)) : 0u;
			code |= mesh_order_spread10(q) << (2 - k);
		}
		sorted &= code >= prev;
		prev = code;
		for (int j = 0; j < 3; j++) {
			if (t[j] > next_new)
				first_use = false;
			if (t[j] == next_new)
				next_new++;
		}
	}
	CHECK(sorted, "Morton codes not sorted");
	CHECK(first_use && next_new == m.vertex_count, "vertices not in first-use order");
	/* an unused vertex is dropped */
	const char *off = "OFF\n4 1 0\n9 9 9\n0 0 0\n1 0 0\n0 1 0\n3 1 2 3\n";
	struct scene_mesh u;
	CHECK(mesh_parse_off(a, "u.off", (const uint8_t *)off, strlen(off), &u) == 0, "parse");
	CHECK(mesh_order_morton(a, &u) == 0 && u.vertex_count == 3 && u.positions[0] == 0, "unused vertex dropped");
	free(copy.positions);
	free(copy.indices);
}

int
main(void)
{
	RUN(loaders_agree);
	RUN(obj_corner_normals);
	RUN(normals_area_weighted);
	RUN(normals_cancelled_fall_back);
	RUN(degenerate_dropped_with_warning);
	RUN(off_bad_inputs);
	RUN(obj_bad_inputs);
	RUN(ply_bad_inputs);
	RUN(files_bad);
	RUN(arena_holds_only_the_mesh);
	RUN(teapot_counts);
	RUN(teapot_welded_and_outward);
	RUN(loop_counts_and_sphere);
	RUN(loop_boundary);
	RUN(morton_same_triangles);
	RUN(sah_order_same_triangles);
	RUN(order_lowers_tree_cost);
	return test_summary("test_mesh");
}
