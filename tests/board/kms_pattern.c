/* kms_pattern.c: the KMS backend's end-to-end test program.
 *
 * Guest (on the virtual board):
 *   kms_pattern [--card C] [--connector N] [--mode M] [--buffers 2|3] [--frames N]
 *               [--tag T]   (screendumps are named T<name>: Tbefore, Tpattern, ...)
 *               [--no-snap] (no screendump requests: error-path runs)
 *     holds a plain fd on the card (so the kernel's lastclose does not put
 *     fbcon back for us: only kms_close may), asks the host for a screendump
 *     "before", opens KMS, presents N frames (frame f draws the pattern with
 *     a marker box whose place and colour depend on f, so the last one on
 *     screen proves the flips landed), asks for "pattern", closes, asks for
 *     "restored". Prints "kms_pattern: <kms_describe> frames N shown N fps F".
 * Host:
 *   kms_pattern --expect W H FRAME out.ppm   the picture frame FRAME should give
 *   kms_pattern --compare A.ppm B.ppm [TOL]  0 if every channel differs by <= TOL
 *   kms_pattern --differ A.ppm B.ppm         0 if the pictures differ
 *   kms_pattern --nonblack A.ppm             0 if some pixel is not black
 *
 * Screendumps: "BOARD_SNAP name" on stdout, then one line from the host on
 * /dev/ttyS1 (tests/board/run-board); without ttyS1 it waits 3 s.
 */
#include "arena.h"
#include "err.h"
#include "kms.h"

#include <fcntl.h>
#include <poll.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/mman.h>
#include <unistd.h>
#include <xf86drm.h>

/* >>pattern: the same function draws the guest's frames and the host's expectation */

static uint32_t
pattern_pixel(uint32_t x, uint32_t y, uint32_t w, uint32_t h, uint32_t frame)
{
	static const uint32_t bars[8] = {0xffffff, 0xffff00, 0x00ffff, 0x00ff00,
					 0xff00ff, 0xff0000, 0x0000ff, 0x000000};
	uint32_t bx = 16 + (frame * 40) % (w > 96 ? w - 64 : 1), by = 16;
	if (x >= bx && x < bx + 32 && y >= by && y < by + 32)
		return ((frame * 37u) & 255u) << 16 | ((255u - frame * 53u) & 255u) << 8 | 0x80u;
	if (y < h * 2 / 3)
		return bars[x * 8 / w];
	uint32_t r = w > 1 ? x * 255 / (w - 1) : 0;
	uint32_t g = h > 1 ? y * 255 / (h - 1) : 0;
	return r << 16 | g << 8 | (255 - r);
}

static void
draw(const struct kms_buffer *b, uint32_t frame)
{
	for (uint32_t y = 0; y < b->height; y++) {
		uint32_t *row = (uint32_t *)((uint8_t *)b->map + (size_t)y * b->stride);
		for (uint32_t x = 0; x < b->width; x++)
			row[x] = pattern_pixel(x, y, b->width, b->height, frame);
	}
}

/* >>ppm */

struct ppm {
	uint32_t w, h;
	uint8_t *rgb;
};

static int
ppm_read(const char *path, struct ppm *p)
{
	FILE *f = fopen(path, "rb");
	if (!f) {
		fprintf(stderr, "kms_pattern: cannot open %s\n", path);
		return -1;
	}
	unsigned w = 0, h = 0, max = 0;
	if (fscanf(f, "P6 %u %u %u", &w, &h, &max) != 3 || max != 255 || fgetc(f) == EOF ||
	    w == 0 || h == 0 || w > 16384 || h > 16384) {
		fprintf(stderr, "kms_pattern: %s is not an 8-bit P6 PPM\n", path);
		fclose(f);
		return -1;
	}
	p->w = w;
	p->h = h;
	p->rgb = malloc((size_t)w * h * 3);
	size_t n = p->rgb ? fread(p->rgb, 1, (size_t)w * h * 3, f) : 0;
	fclose(f);
	if (n != (size_t)w * h * 3) {
		fprintf(stderr, "kms_pattern: %s is short\n", path);
		return -1;
	}
	return 0;
}

static int
expect(uint32_t w, uint32_t h, uint32_t frame, const char *out)
{
	FILE *f = fopen(out, "wb");
	if (!f)
		return 1;
	fprintf(f, "P6\n%u %u\n255\n", w, h);
	for (uint32_t y = 0; y < h; y++)
		for (uint32_t x = 0; x < w; x++) {
			uint32_t c = pattern_pixel(x, y, w, h, frame);
			uint8_t px[3] = {(uint8_t)(c >> 16), (uint8_t)(c >> 8), (uint8_t)c};
			fwrite(px, 1, 3, f);
		}
	return fclose(f) != 0;
}

/* Returns the number of differing pixels (channel difference > tol), or -1. */
static long
compare(const char *a, const char *b, int tol, int quiet)
{
	struct ppm pa, pb;
	if (ppm_read(a, &pa) || ppm_read(b, &pb))
		return -1;
	if (pa.w != pb.w || pa.h != pb.h) {
		if (!quiet)
			printf("size differs: %s is %ux%u, %s is %ux%u\n", a, pa.w, pa.h, b, pb.w, pb.h);
		return (long)pa.w * pa.h + 1;
	}
	long bad = 0;
	int maxd = 0;
	uint32_t fx = 0, fy = 0;
	for (uint32_t i = 0; i < pa.w * pa.h; i++) {
		int worst = 0;
		for (int c = 0; c < 3; c++) {
			int d = abs((int)pa.rgb[i * 3 + (uint32_t)c] - (int)pb.rgb[i * 3 + (uint32_t)c]);
			if (d > worst)
				worst = d;
		}
		if (worst > maxd)
			maxd = worst;
		if (worst > tol) {
			if (bad == 0) {
				fx = i % pa.w;
				fy = i / pa.w;
			}
			bad++;
		}
	}
	if (!quiet) {
		printf("%s vs %s: %ux%u, %ld pixels differ by more than %d (max difference %d)", a, b,
		       pa.w, pa.h, bad, tol, maxd);
		if (bad)
			printf(", first at (%u, %u)", fx, fy);
		printf("\n");
	}
	free(pa.rgb);
	free(pb.rgb);
	return bad;
}

/* >>guest */

static const char *tag = "";
static int no_snap;

static void
snap(const char *name)
{
	if (no_snap)
		return;
	printf("BOARD_SNAP %s%s\n", tag, name);
	fflush(stdout);
	int fd = open("/dev/ttyS1", O_RDONLY | O_NOCTTY);
	if (fd < 0) {
		sleep(3);
		return;
	}
	struct pollfd p = {.fd = fd, .events = POLLIN};
	char c = 0;
	while (c != '\n' && poll(&p, 1, 60000) > 0 && read(fd, &c, 1) == 1)
		;
	close(fd);
}

static double
now_s(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

int
main(int argc, char **argv)
{
	if (argc >= 6 && strcmp(argv[1], "--expect") == 0)
		return expect((uint32_t)atoi(argv[2]), (uint32_t)atoi(argv[3]), (uint32_t)atoi(argv[4]),
			      argv[5]);
	if (argc >= 4 && strcmp(argv[1], "--compare") == 0) {
		long bad = compare(argv[2], argv[3], argc > 4 ? atoi(argv[4]) : 0, 0);
		return bad == 0 ? 0 : 1;
	}
	if (argc >= 3 && strcmp(argv[1], "--nonblack") == 0) {
		struct ppm p;
		if (ppm_read(argv[2], &p))
			return 1;
		size_t lit = 0;
		for (size_t i = 0; i < (size_t)p.w * p.h * 3; i++)
			lit += p.rgb[i] != 0;
		printf("%s: %zu non-zero channels\n", argv[2], lit);
		return lit > 0 ? 0 : 1;
	}
	if (argc >= 4 && strcmp(argv[1], "--differ") == 0) {
		long bad = compare(argv[2], argv[3], 0, 1);
		printf("%s vs %s: %ld pixels differ\n", argv[2], argv[3], bad);
		return bad > 0 ? 0 : 1;
	}

	struct kms_options o = {NULL, NULL, NULL, 2};
	uint32_t frames = 8;
	for (int i = 1; i < argc; i += 2) {
		if (strcmp(argv[i], "--no-snap") == 0) {
			no_snap = 1;
			i--;
			continue;
		}
		if (i + 1 >= argc) {
			fprintf(stderr, "kms_pattern: %s needs a value\n", argv[i]);
			return 2;
		}
		if (strcmp(argv[i], "--card") == 0)
			o.card = argv[i + 1];
		else if (strcmp(argv[i], "--connector") == 0)
			o.connector = argv[i + 1];
		else if (strcmp(argv[i], "--mode") == 0)
			o.mode = argv[i + 1];
		else if (strcmp(argv[i], "--buffers") == 0)
			o.buffers = (uint32_t)atoi(argv[i + 1]);
		else if (strcmp(argv[i], "--tag") == 0)
			tag = argv[i + 1];
		else if (strcmp(argv[i], "--frames") == 0)
			frames = (uint32_t)atoi(argv[i + 1]);
		else {
			fprintf(stderr, "kms_pattern: unknown option %s\n", argv[i]);
			return 2;
		}
	}
	size_t cap = 1u << 20;
	void *mem = malloc(cap);
	arena a;
	arena_init(&a, "permanent", mem, cap);

	/* held open across kms_close: see the header comment */
	int keeper = open(o.card ? o.card : "/dev/dri/card0", O_RDWR | O_CLOEXEC);
	/* the first opener became master; kms_open must be able to take it */
	if (keeper >= 0)
		drmDropMaster(keeper);
	snap("before");
	struct kms *k = NULL;
	int st = kms_open(&a, &o, &k);
	if (st != 0)
		return st;
	char desc[128];
	kms_describe(k, desc, sizeof(desc));
	double t0 = now_s();
	for (uint32_t f = 0; f < frames && st == 0; f++) {
		uint32_t b = kms_next_buffer(k);
		draw(kms_get_buffer(k, b), f);
		st = kms_present(k, b);
	}
	/* let the last flip land before the picture is taken */
	if (st == 0)
		st = kms_wait(k);
	double dt = now_s() - t0;
	const struct kms_buffer *b0 = kms_get_buffer(k, 0);
	printf("kms_pattern %s: %s frames %u shown %llu in %.3f s (%.1f fps) stride %u fd %d\n",
	       tag[0] ? tag : "-", desc, frames, (unsigned long long)kms_frames_shown(k), dt,
	       dt > 0 ? (double)kms_frames_shown(k) / dt : 0.0, b0->stride, b0->dmabuf_fd);
	fflush(stdout);
	if (st != 0) {
		fprintf(stderr, "kms_pattern: kms_present failed (%d)\n", st);
		kms_close(k);
		return 1;
	}
	/* what a Vulkan import (lavapipe maps dma-bufs) relies on: the PRIME
	 * fd maps, and shows what was written through the dumb/GBM map */
	const struct kms_buffer *fb = kms_get_buffer(k, 0);
	if (fb->dmabuf_fd >= 0) {
		size_t len = (size_t)fb->stride * fb->height;
		void *m = mmap(NULL, len, PROT_READ, MAP_SHARED, fb->dmabuf_fd, 0);
		int same = m != MAP_FAILED && memcmp(m, fb->map, len) == 0;
		printf("kms_pattern %s: prime mmap %s\n", tag[0] ? tag : "-",
		       m == MAP_FAILED ? "fails" : same ? "ok" : "differs");
		if (m != MAP_FAILED)
			munmap(m, len);
	}
	snap("pattern");
	int cd = kms_check_display(k);
	printf("kms_pattern %s: kms_check_display %d\n", tag[0] ? tag : "-", cd);
	kms_close(k);
	snap("restored");
	if (keeper >= 0)
		close(keeper);
	return cd == 0 ? 0 : 1;
}
