/* screen_compare: is a QEMU screendump (PPM) faust's frame (PNG), shown at
 * the display's size with its aspect kept and black bars around it?
 *
 *   screen_compare SCREEN.ppm FRAME.png TOLERANCE
 *
 * The letterbox rectangle and the nearest-neighbour mapping are worked out
 * here independently of src/present.c: the largest rectangle of the frame's
 * aspect that fits, centred; screen pixel p shows frame pixel
 * (p - origin) * frame_size / rect_size. Every channel of every screen pixel
 * must be within TOLERANCE; the bars must be black. Prints one line; exit 0
 * on a match.
 */
#include <png.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

static uint8_t *
read_ppm(const char *path, unsigned *w, unsigned *h)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return NULL;
	unsigned maxv;
	if (fscanf(f, "P6 %u %u %u", w, h, &maxv) != 3 || maxv != 255) {
		fclose(f);
		return NULL;
	}
	fgetc(f);
	size_t n = (size_t)*w * *h * 3;
	uint8_t *p = malloc(n);
	if (p && fread(p, 1, n, f) != n) {
		free(p);
		p = NULL;
	}
	fclose(f);
	return p;
}

static uint8_t *
read_png(const char *path, unsigned *w, unsigned *h)
{
	png_image img = {0};
	img.version = PNG_IMAGE_VERSION;
	if (!png_image_begin_read_from_file(&img, path))
		return NULL;
	img.format = PNG_FORMAT_RGB;
	uint8_t *p = malloc(PNG_IMAGE_SIZE(img));
	if (!p || !png_image_finish_read(&img, NULL, p, 0, NULL)) {
		free(p);
		return NULL;
	}
	*w = img.width;
	*h = img.height;
	return p;
}

int
main(int argc, char **argv)
{
	if (argc != 4) {
		fprintf(stderr, "usage: screen_compare SCREEN.ppm FRAME.png TOLERANCE\n");
		return 2;
	}
	unsigned sw, sh, fw, fh;
	uint8_t *screen = read_ppm(argv[1], &sw, &sh);
	uint8_t *frame = read_png(argv[2], &fw, &fh);
	int tol = atoi(argv[3]);
	if (!screen || !frame) {
		printf("screen_compare: cannot read %s\n", !screen ? argv[1] : argv[2]);
		return 1;
	}
	unsigned long long rw = sw, rh = (unsigned long long)sw * fh / fw;
	if (rh > sh) {
		rh = sh;
		rw = (unsigned long long)sh * fw / fh;
	}
	unsigned x0 = (unsigned)((sw - rw) / 2), y0 = (unsigned)((sh - rh) / 2);
	unsigned long bad = 0, bar_bad = 0;
	int worst = 0;
	for (unsigned y = 0; y < sh; y++)
		for (unsigned x = 0; x < sw; x++) {
			const uint8_t *s = &screen[((size_t)y * sw + x) * 3];
			int inside = x >= x0 && y >= y0 && x < x0 + rw && y < y0 + rh;
			for (int c = 0; c < 3; c++) {
				int want = 0;
				if (inside) {
					unsigned fx = (unsigned)((x - x0) * (unsigned long long)fw / rw);
					unsigned fy = (unsigned)((y - y0) * (unsigned long long)fh / rh);
					want = frame[((size_t)fy * fw + fx) * 3 + (unsigned)c];
				}
				int d = abs((int)s[c] - want);
				if (d > worst)
					worst = d;
				if (d > tol) {
					if (inside)
						bad++;
					else
						bar_bad++;
				}
			}
		}
	printf("screen_compare: screen %ux%u, frame %ux%u at %u,%u size %llux%llu: %lu frame and %lu bar "
	       "values off by more than %d (worst %d)\n",
	       sw, sh, fw, fh, x0, y0, rw, rh, bad, bar_bad, tol, worst);
	free(screen);
	free(frame);
	return bad || bar_bad ? 1 : 0;
}
