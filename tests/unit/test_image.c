/* test_image: PNG through libpng on the TLSF heap, PFM write/read and the
 * error paths (codes and messages) of src/image.c. */
#include "err.h"
#include "heap.h"
#include "image.h"
#include "support.h"

#include <fcntl.h>
#include <png.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[] = "/tmp/faust-test-image-XXXXXX";
static char path_buf[512];

static const char *
tmp(const char *name)
{
	snprintf(path_buf, sizeof(path_buf), "%s/%s", dir, name);
	return path_buf;
}

static heap *
new_heap(size_t bytes)
{
	heap *h = malloc(sizeof(*h));
	void *mem = malloc(bytes);
	if (!h || !mem || heap_init(h, mem, bytes) != 0)
		exit(1);
	return h;
}

static void
write_file(const char *path, const void *data, size_t n)
{
	FILE *f = fopen(path, "wb");
	if (!f || fwrite(data, 1, n, f) != n || fclose(f) != 0) {
		fprintf(stderr, "cannot write %s\n", path);
		exit(1);
	}
}

/* stderr of one call, to check what the user would read */
static char err_text[1024];
static int saved_fd = -1;
static void
capture_begin(void)
{
	fflush(stderr);
	saved_fd = dup(2);
	int fd = open(tmp("stderr.txt"), O_WRONLY | O_CREAT | O_TRUNC, 0600);
	dup2(fd, 2);
	close(fd);
}

static const char *
capture_end(void)
{
	fflush(stderr);
	dup2(saved_fd, 2);
	close(saved_fd);
	FILE *f = fopen(tmp("stderr.txt"), "rb");
	size_t n = f ? fread(err_text, 1, sizeof(err_text) - 1, f) : 0;
	err_text[n] = '\0';
	if (f)
		fclose(f);
	return err_text;
}

TEST(png_round_trip_on_the_heap)
{
	heap *hp = new_heap(4u << 20);
	arena *a = test_arena(1 << 20);
	enum { W = 37, H = 23, STRIDE = W * 4 + 12 };
	static uint8_t px[H * STRIDE];
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W * 4; x++)
			px[y * STRIDE + x] = (uint8_t)(x * 7 + y * 13);
	int st = image_write_png(hp, tmp("a.png"), px, W, H, STRIDE);
	CHECK(st == 0, "write returned %d", st);
	CHECK(hp->stats.scope_allocs[HEAP_SCOPE_OTHER] > 0, "libpng did not allocate from the heap");
	for (int s = 0; s < HEAP_SCOPES; s++)
		CHECK(s == HEAP_SCOPE_OTHER || hp->stats.scope_allocs[s] == 0, "scope %d used", s);
	CHECK(hp->stats.live == 0, "libpng left %zu blocks", hp->stats.live);
	uint8_t *back = NULL;
	uint32_t w = 0, h = 0;
	st = image_read_png(hp, a, tmp("a.png"), &back, &w, &h);
	CHECK(st == 0 && w == W && h == H, "read %d: %ux%u", st, w, h);
	int diff = 0;
	for (int y = 0; back && y < H; y++)
		diff += memcmp(back + y * W * 4, px + y * STRIDE, W * 4) != 0;
	CHECK(diff == 0, "%d rows differ", diff);
	CHECK(hp->stats.live == 0 && heap_check(hp) == 0, "heap after read: live %zu check %d",
	      hp->stats.live, heap_check(hp));
	CHECK(hp->stats.peak > 0, "peak %zu", hp->stats.peak);
}

TEST(png_converts_grey_to_rgba)
{
	/* written by libpng's simplified API (tests may use libc malloc) */
	png_image img;
	memset(&img, 0, sizeof(img));
	img.version = PNG_IMAGE_VERSION;
	img.width = 3;
	img.height = 2;
	img.format = PNG_FORMAT_GRAY;
	uint8_t grey[6] = {0, 50, 100, 150, 200, 255};
	CHECK(png_image_write_to_file(&img, tmp("g.png"), 0, grey, 3, NULL), "libpng write");
	heap *hp = new_heap(1u << 20);
	arena *a = test_arena(1 << 16);
	uint8_t *px = NULL;
	uint32_t w = 0, h = 0;
	int st = image_read_png(hp, a, tmp("g.png"), &px, &w, &h);
	CHECK(st == 0 && w == 3 && h == 2, "read %d %ux%u", st, w, h);
	int ok = 1;
	for (int i = 0; px && i < 6; i++)
		ok &= px[i * 4] == grey[i] && px[i * 4 + 1] == grey[i] && px[i * 4 + 2] == grey[i] &&
		      px[i * 4 + 3] == 255;
	CHECK(ok, "grey pixels not expanded to RGBA with alpha 255");
}

TEST(png_errors)
{
	heap *hp = new_heap(1u << 20);
	arena *a = test_arena(1 << 16);
	uint8_t *px = NULL;
	uint32_t w, h;
	capture_begin();
	int st = image_read_png(hp, a, tmp("missing.png"), &px, &w, &h);
	const char *msg = capture_end();
	CHECK(st == FAUST_EXIT_IO && strstr(msg, "No such file"), "missing: %d '%s'", st, msg);

	write_file(tmp("text.png"), "hello, not a png at all", 23);
	capture_begin();
	st = image_read_png(hp, a, tmp("text.png"), &px, &w, &h);
	msg = capture_end();
	CHECK(st == FAUST_EXIT_INPUT && strstr(msg, "not a PNG"), "text: %d '%s'", st, msg);

	/* a real PNG cut in half: libpng's error longjmps back to us */
	uint8_t img[64 * 64 * 4];
	for (size_t i = 0; i < sizeof(img); i++)
		img[i] = (uint8_t)(i * 2654435761u >> 13); /* incompressible-ish */
	CHECK(image_write_png(hp, tmp("full.png"), img, 64, 64, 256) == 0, "write");
	FILE *f = fopen(tmp("full.png"), "rb");
	static uint8_t buf[1 << 16];
	size_t n = fread(buf, 1, sizeof(buf), f);
	fclose(f);
	write_file(tmp("half.png"), buf, n / 2);
	size_t pos = a->pos;
	capture_begin();
	st = image_read_png(hp, a, tmp("half.png"), &px, &w, &h);
	msg = capture_end();
	CHECK(st == FAUST_EXIT_INPUT && strstr(msg, "half.png"), "truncated: %d '%s'", st, msg);
	CHECK(a->pos == pos, "failed read left %zu bytes in the arena", a->pos - pos);
	CHECK(hp->stats.live == 0 && heap_check(hp) == 0, "heap after a longjmp: live %zu",
	      hp->stats.live);

	capture_begin();
	st = image_write_png(hp, "/nonexistent-dir/x.png", img, 4, 4, 16);
	msg = capture_end();
	CHECK(st == FAUST_EXIT_IO && strstr(msg, "No such file"), "bad dir: %d '%s'", st, msg);

	/* a heap too small for zlib's state: a clean MEMORY error, no leak */
	heap *tiny = new_heap(16u << 10);
	capture_begin();
	st = image_write_png(tiny, tmp("tiny.png"), img, 64, 64, 256);
	msg = capture_end();
	CHECK(st == FAUST_EXIT_MEMORY, "tiny heap: %d '%s'", st, msg);
	CHECK(tiny->stats.failures > 0 && tiny->stats.live == 0, "tiny heap: %llu failures, %zu live",
	      (unsigned long long)tiny->stats.failures, tiny->stats.live);
}

TEST(pfm_round_trip_and_layout)
{
	enum { W = 5, H = 3, STRIDE = W * 4 + 2 };
	float src[H * STRIDE];
	for (int i = 0; i < H * STRIDE; i++)
		src[i] = (float)i * 0.25f - 3.0f;
	CHECK(image_write_pfm(tmp("a.pfm"), src, W, H, 4, STRIDE) == 0, "write");
	FILE *f = fopen(tmp("a.pfm"), "rb");
	uint8_t buf[512];
	size_t n = fread(buf, 1, sizeof(buf), f);
	fclose(f);
	const char *hdr = "PF\n5 3\n-1.0\n";
	size_t hl = strlen(hdr);
	CHECK(n == hl + W * H * 12, "file is %zu bytes", n);
	CHECK(memcmp(buf, hdr, hl) == 0, "header '%.12s'", (const char *)buf);
	/* first value in the file: bottom row, left pixel, red, little-endian */
	float bottom_left = src[(H - 1) * STRIDE];
	uint32_t u;
	memcpy(&u, &bottom_left, 4);
	uint8_t le[4] = {(uint8_t)u, (uint8_t)(u >> 8), (uint8_t)(u >> 16), (uint8_t)(u >> 24)};
	CHECK(memcmp(buf + hl, le, 4) == 0, "first stored float is not the bottom-left red");

	arena *a = test_arena(1 << 16);
	float *rgb = NULL;
	uint32_t w = 0, h = 0;
	CHECK(image_read_pfm(a, tmp("a.pfm"), &rgb, &w, &h) == 0 && w == W && h == H, "read");
	int bad = 0;
	for (int y = 0; rgb && y < H; y++)
		for (int x = 0; x < W; x++)
			for (int c = 0; c < 3; c++)
				bad += rgb[(y * W + x) * 3 + c] != src[y * STRIDE + x * 4 + c];
	CHECK(bad == 0, "%d values differ after the round trip", bad);
}

TEST(pfm_grey_big_endian)
{
	/* "Pf", positive scale: big-endian greys; 2x1 */
	uint8_t f[64];
	const char *hdr = "Pf\n2 1\n1.0\n";
	size_t hl = strlen(hdr);
	memcpy(f, hdr, hl);
	float v[2] = {0.5f, -2.0f};
	for (int i = 0; i < 2; i++) {
		uint32_t u;
		memcpy(&u, &v[i], 4);
		for (int b = 0; b < 4; b++)
			f[hl + (size_t)i * 4 + (size_t)b] = (uint8_t)(u >> (24 - 8 * b));
	}
	write_file(tmp("g.pfm"), f, hl + 8);
	arena *a = test_arena(1 << 16);
	float *rgb = NULL;
	uint32_t w = 0, h = 0;
	CHECK(image_read_pfm(a, tmp("g.pfm"), &rgb, &w, &h) == 0 && w == 2 && h == 1, "read");
	CHECK(rgb && rgb[0] == 0.5f && rgb[2] == 0.5f && rgb[3] == -2.0f && rgb[5] == -2.0f,
	      "grey not expanded");
}

static void
pfm_bad(const char *name, const void *data, size_t n, int want, const char *want_text)
{
	write_file(tmp(name), data, n);
	arena *a = test_arena(1 << 16);
	float *rgb = NULL;
	uint32_t w, h;
	capture_begin();
	int st = image_read_pfm(a, tmp(name), &rgb, &w, &h);
	const char *msg = capture_end();
	CHECK(st == want && strstr(msg, want_text) && strstr(msg, name),
	      "%s: status %d (want %d), message '%s' (want '%s')", name, st, want, msg, want_text);
	CHECK(a->pos == 0, "%s: failed read left %zu bytes in the arena", name, a->pos);
	free(a->base);
	free(a);
}

TEST(pfm_errors)
{
	pfm_bad("p6.pfm", "P6\n2 2\n255\n", 11, FAUST_EXIT_INPUT, ":1: not a PFM");
	pfm_bad("zero.pfm", "PF\n0 4\n-1.0\n", 12, FAUST_EXIT_INPUT, ":2: bad width");
	pfm_bad("neg.pfm", "PF\n4 -4\n-1.0\n", 13, FAUST_EXIT_INPUT, ":2: bad height");
	pfm_bad("huge.pfm", "PF\n99999 4\n-1.0\n", 16, FAUST_EXIT_INPUT, "bad width");
	pfm_bad("scale.pfm", "PF\n4 4\n0.0\n", 11, FAUST_EXIT_INPUT, ":3: bad scale");
	pfm_bad("text.pfm", "PF\n4 4\nabc\n", 11, FAUST_EXIT_INPUT, "bad scale");
	pfm_bad("empty.pfm", "", 0, FAUST_EXIT_INPUT, "not a PFM");
	/* 30000x30000 floats, 10.8 GB, announced by a 30-byte file */
	pfm_bad("absurd.pfm", "PF\n30000 30000\n-1.0\n", 20, FAUST_EXIT_INPUT, "truncated");
	uint8_t t[13 + 40];
	memcpy(t, "PF\n2 2\n-1.0\n", 12);
	memset(t + 12, 0, 40);
	pfm_bad("short.pfm", t, 12 + 40, FAUST_EXIT_INPUT, "truncated");
	arena *a = test_arena(1 << 16);
	float *rgb;
	uint32_t w, h;
	capture_begin();
	int st = image_read_pfm(a, tmp("none.pfm"), &rgb, &w, &h);
	const char *msg = capture_end();
	CHECK(st == FAUST_EXIT_IO && strstr(msg, "No such file"), "missing: %d '%s'", st, msg);
	float px[3] = {1, 2, 3};
	capture_begin();
	st = image_write_pfm("/nonexistent-dir/x.pfm", px, 1, 1, 3, 3);
	msg = capture_end();
	CHECK(st == FAUST_EXIT_IO && strstr(msg, "No such file"), "bad dir: %d '%s'", st, msg);
	if (access("/dev/full", W_OK) == 0) {
		capture_begin();
		st = image_write_pfm("/dev/full", px, 1, 1, 3, 3);
		msg = capture_end();
		CHECK(st == FAUST_EXIT_IO && strstr(msg, "No space"), "/dev/full: %d '%s'", st, msg);
	}
}

int
main(void)
{
	if (!mkdtemp(dir)) {
		perror("mkdtemp");
		return 1;
	}
	RUN(png_round_trip_on_the_heap);
	RUN(png_converts_grey_to_rgba);
	RUN(png_errors);
	RUN(pfm_round_trip_and_layout);
	RUN(pfm_grey_big_endian);
	RUN(pfm_errors);
	char cmd[600];
	snprintf(cmd, sizeof(cmd), "rm -rf '%s'", dir);
	if (system(cmd) != 0)
		fprintf(stderr, "could not remove %s\n", dir);
	return test_summary("test_image");
}
