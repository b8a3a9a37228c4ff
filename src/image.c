/* image.c: PNG through libpng on the TLSF heap, PFM by hand (see image.h). */
#include "image.h"

#include "err.h"
#include "outfile.h"

#include <errno.h>
#include <png.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

// >>png

/* What libpng's callbacks tell the caller; lives across the longjmp. */
struct pngio {
	heap *hp;
	int oom; /* the heap or arena said no */
	char msg[192];
};

static png_voidp
heap_png_alloc(png_structp png, png_alloc_size_t size)
{
	struct pngio *ctx = png_get_mem_ptr(png);
	void *p = heap_alloc(ctx->hp, size, 16, HEAP_SCOPE_OTHER);
	if (!p)
		ctx->oom = 1;
	return p;
}

static void
heap_png_free(png_structp png, png_voidp p)
{
	struct pngio *ctx = png_get_mem_ptr(png);
	heap_free(ctx->hp, p);
}

/* libpng requires that this does not return: it longjmps to the setjmp in
 * the calling function, which reports ctx->msg and cleans up. */
static void
on_png_error(png_structp png, png_const_charp msg)
{
	struct pngio *ctx = png_get_error_ptr(png);
	snprintf(ctx->msg, sizeof(ctx->msg), "%s", msg);
	png_longjmp(png, 1);
}

static void
on_png_warning(png_structp png, png_const_charp msg)
{
	/* libpng warnings (odd ancillary chunks) do not change the pixels. */
	(void)png;
	(void)msg;
}

/* Everything libpng does between setjmp and the end lives here, so the
 * function holding the jmp_buf has no locals that change after setjmp. */
static void
write_png_rows(png_structp png, png_infop info, const uint8_t *rgba8, uint32_t w, uint32_t h,
	       uint32_t stride)
{
	png_set_IHDR(png, info, w, h, 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
		     PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
	png_write_info(png, info);
	for (uint32_t y = 0; y < h; y++)
		png_write_row(png, rgba8 + (size_t)y * stride);
	png_write_end(png, NULL);
}

int
image_write_png(heap *hp, const char *path, const uint8_t *rgba8, uint32_t w, uint32_t h,
		uint32_t stride)
{
	if (w == 0 || h == 0 || w > IMAGE_MAX_DIM || h > IMAGE_MAX_DIM || stride / 4 < w)
		return err_fail(FAUST_EXIT_FAIL, "%s: cannot write a %ux%u image with stride %u", path,
				w, h, stride);
	struct pngio ctx = {hp, 0, ""};
	png_structp png = png_create_write_struct_2(PNG_LIBPNG_VER_STRING, &ctx, on_png_error,
						    on_png_warning, &ctx, heap_png_alloc,
						    heap_png_free);
	if (!png)
		return err_fail(FAUST_EXIT_MEMORY, "%s: no heap memory for libpng", path);
	png_infop info = png_create_info_struct(png);
	if (!info) {
		png_destroy_write_struct(&png, NULL);
		return err_fail(FAUST_EXIT_MEMORY, "%s: no heap memory for libpng", path);
	}
	struct outfile of;
	if (outfile_open(&of, path) != 0) {
		png_destroy_write_struct(&png, &info);
		return FAUST_EXIT_IO;
	}
	if (setjmp(png_jmpbuf(png))) {
		int e = errno;
		png_destroy_write_struct(&png, &info);
		outfile_discard(&of);
		if (ctx.oom)
			return err_fail(FAUST_EXIT_MEMORY, "%s: heap too small for libpng (%s)", path,
					ctx.msg);
		return err_fail(FAUST_EXIT_IO, "cannot write %s: %s (%s)", path, ctx.msg,
				strerror(e ? e : EIO));
	}
	png_init_io(png, of.fp);
	write_png_rows(png, info, rgba8, w, h, stride);
	png_destroy_write_struct(&png, &info);
	return outfile_commit(&of);
}

struct pngout {
	uint8_t *px;
	uint32_t w, h;
};

static void
read_png_rows(png_structp png, png_infop info, arena *a, struct pngout *out)
{
	struct pngio *ctx = png_get_error_ptr(png);
	png_uint_32 w, h;
	int depth, type;
	png_read_info(png, info);
	png_get_IHDR(png, info, &w, &h, &depth, &type, NULL, NULL, NULL);
	if (type == PNG_COLOR_TYPE_PALETTE)
		png_set_palette_to_rgb(png);
	if (type == PNG_COLOR_TYPE_GRAY && depth < 8)
		png_set_expand_gray_1_2_4_to_8(png);
	if (png_get_valid(png, info, PNG_INFO_tRNS))
		png_set_tRNS_to_alpha(png);
	if (depth == 16)
		png_set_strip_16(png);
	if (type == PNG_COLOR_TYPE_GRAY || type == PNG_COLOR_TYPE_GRAY_ALPHA)
		png_set_gray_to_rgb(png);
	if (!(type & PNG_COLOR_MASK_ALPHA) && !png_get_valid(png, info, PNG_INFO_tRNS))
		png_set_filler(png, 0xff, PNG_FILLER_AFTER);
	int passes = png_set_interlace_handling(png);
	png_read_update_info(png, info);
	if (png_get_rowbytes(png, info) != (size_t)w * 4)
		png_error(png, "unexpected row layout after conversion to RGBA8");
	uint8_t *px = arena_try_push(a, (size_t)w * 4, h, 16);
	if (!px) {
		ctx->oom = 1;
		png_error(png, "arena too small for the pixels");
	}
	for (int pass = 0; pass < passes; pass++)
		for (png_uint_32 y = 0; y < h; y++)
			png_read_row(png, px + (size_t)y * w * 4, NULL);
	png_read_end(png, NULL);
	out->px = px;
	out->w = w;
	out->h = h;
}

int
image_read_png(heap *hp, arena *a, const char *path, uint8_t **rgba8, uint32_t *w, uint32_t *h)
{
	FILE *fp = fopen(path, "rb");
	if (!fp)
		return err_fail(FAUST_EXIT_IO, "cannot read %s: %s", path, strerror(errno));
	uint8_t sig[8];
	size_t got = fread(sig, 1, sizeof(sig), fp);
	if (got != sizeof(sig) || png_sig_cmp(sig, 0, sizeof(sig)) != 0) {
		int bad_io = ferror(fp);
		int e = errno;
		fclose(fp);
		if (bad_io)
			return err_fail(FAUST_EXIT_IO, "cannot read %s: %s", path, strerror(e));
		return err_input(path, 0, "not a PNG file");
	}
	struct pngio ctx = {hp, 0, ""};
	png_structp png = png_create_read_struct_2(PNG_LIBPNG_VER_STRING, &ctx, on_png_error,
						   on_png_warning, &ctx, heap_png_alloc,
						   heap_png_free);
	png_infop info = png ? png_create_info_struct(png) : NULL;
	if (!info) {
		png_destroy_read_struct(png ? &png : NULL, NULL, NULL);
		fclose(fp);
		return err_fail(FAUST_EXIT_MEMORY, "%s: no heap memory for libpng", path);
	}
	struct pngout out = {NULL, 0, 0};
	arena_temp t = arena_temp_begin(a);
	if (setjmp(png_jmpbuf(png))) {
		png_destroy_read_struct(&png, &info, NULL);
		fclose(fp);
		arena_temp_end(t);
		if (ctx.oom)
			return err_fail(FAUST_EXIT_MEMORY, "%s: %s", path, ctx.msg);
		return err_input(path, 0, "bad PNG: %s", ctx.msg);
	}
	png_init_io(png, fp);
	png_set_sig_bytes(png, (int)sizeof(sig));
	png_set_user_limits(png, IMAGE_MAX_DIM, IMAGE_MAX_DIM);
	read_png_rows(png, info, a, &out);
	png_destroy_read_struct(&png, &info, NULL);
	fclose(fp);
	*rgba8 = out.px;
	*w = out.w;
	*h = out.h;
	return 0;
}

// >>pfm

/* PFM stores IEEE floats in the byte order the scale's sign names. */
static void
put_le32(uint8_t *b, float f)
{
	uint32_t u;
	memcpy(&u, &f, sizeof(u));
	b[0] = (uint8_t)u;
	b[1] = (uint8_t)(u >> 8);
	b[2] = (uint8_t)(u >> 16);
	b[3] = (uint8_t)(u >> 24);
}

static float
get32(const uint8_t *b, int little)
{
	uint32_t u = little ? (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 |
				      (uint32_t)b[3] << 24
			    : (uint32_t)b[3] | (uint32_t)b[2] << 8 | (uint32_t)b[1] << 16 |
				      (uint32_t)b[0] << 24;
	float f;
	memcpy(&f, &u, sizeof(f));
	return f;
}

int
image_write_pfm(const char *path, const float *rgb_or_rgba, uint32_t w, uint32_t h,
		uint32_t channels_in, uint32_t stride_floats)
{
	if (w == 0 || h == 0 || (channels_in != 3 && channels_in != 4) ||
	    stride_floats / channels_in < w)
		return err_fail(FAUST_EXIT_FAIL, "%s: cannot write a %ux%u PFM from %u channels, stride %u",
				path, w, h, channels_in, stride_floats);
	struct outfile of;
	TRY(outfile_open(&of, path));
	FILE *fp = of.fp;
	fprintf(fp, "PF\n%u %u\n-1.0\n", w, h);
	enum { CHUNK = 1024 }; /* pixels per fwrite */
	uint8_t buf[CHUNK * 12] = {0};
	for (uint32_t r = 0; r < h; r++) {
		/* the file's first row is the image's bottom row */
		const float *row = rgb_or_rgba + (size_t)(h - 1 - r) * stride_floats;
		for (uint32_t x0 = 0; x0 < w; x0 += CHUNK) {
			uint32_t n = w - x0 < CHUNK ? w - x0 : CHUNK;
			for (uint32_t i = 0; i < n; i++)
				for (uint32_t c = 0; c < 3; c++)
					put_le32(buf + i * 12 + c * 4, row[(size_t)(x0 + i) * channels_in + c]);
			if (fwrite(buf, 12, n, fp) != n)
				break; /* the commit sees the stream's error */
		}
	}
	return outfile_commit(&of);
}

/* Next whitespace-separated header token; consumes the one whitespace byte
 * after it (after the scale, that byte is the last of the header). */
static int
pfm_token(FILE *fp, char *tok, size_t cap, int *line, int *tok_line)
{
	int c;
	while ((c = getc(fp)) == ' ' || c == '\t' || c == '\n' || c == '\r')
		if (c == '\n')
			(*line)++;
	*tok_line = *line;
	size_t n = 0;
	while (c != EOF && c != ' ' && c != '\t' && c != '\n' && c != '\r') {
		if (n + 1 >= cap)
			return -1;
		tok[n++] = (char)c;
		c = getc(fp);
	}
	tok[n] = '\0';
	if (c == '\n')
		(*line)++;
	return n ? 0 : -1;
}

static int
pfm_dim(const char *tok, uint32_t *v)
{
	char *end;
	if (tok[0] < '0' || tok[0] > '9')
		return -1;
	errno = 0;
	unsigned long n = strtoul(tok, &end, 10);
	if (errno || *end || n == 0 || n > IMAGE_MAX_DIM)
		return -1;
	*v = (uint32_t)n;
	return 0;
}

/* Reads the pixel rows (file bottom-up) into out (top-down), expanding grey. */
static int
pfm_pixels(FILE *fp, const char *path, float *out, uint32_t w, uint32_t h, uint32_t ch,
	   int little)
{
	size_t row_bytes = (size_t)w * ch * 4;
	for (uint32_t r = 0; r < h; r++) {
		float *dst = out + (size_t)(h - 1 - r) * w * 3;
		uint8_t *raw = (uint8_t *)dst; /* read in place, decode from the back */
		size_t got = fread(raw, 1, row_bytes, fp);
		if (got != row_bytes) {
			if (ferror(fp))
				return err_fail(FAUST_EXIT_IO, "cannot read %s: %s", path, strerror(errno));
			return err_input(path, 0, "truncated: %zu of %zu bytes of pixel data", (size_t)r * row_bytes + got,
					 (size_t)h * row_bytes);
		}
		if (ch == 3) {
			for (size_t i = 0; i < (size_t)w * 3; i++)
				dst[i] = get32(raw + i * 4, little);
		} else {
			/* value i sits at byte 4i and goes to floats 3i..3i+2: going
			 * backwards never overwrites a value not yet read */
			for (size_t i = w; i-- > 0;) {
				float v = get32(raw + i * 4, little);
				dst[i * 3] = v;
				dst[i * 3 + 1] = v;
				dst[i * 3 + 2] = v;
			}
		}
	}
	return 0;
}

int
image_read_pfm(arena *a, const char *path, float **rgb, uint32_t *w, uint32_t *h)
{
	FILE *fp = fopen(path, "rb");
	if (!fp)
		return err_fail(FAUST_EXIT_IO, "cannot read %s: %s", path, strerror(errno));
	char tok[32];
	int line = 1, at = 1, st;
	uint32_t ch = 0, iw = 0, ih = 0;
	double scale = 0;
	if (pfm_token(fp, tok, sizeof(tok), &line, &at) != 0 ||
	    (strcmp(tok, "PF") != 0 && strcmp(tok, "Pf") != 0)) {
		st = err_input(path, 1, "not a PFM file (expected \"PF\" or \"Pf\")");
		goto out;
	}
	ch = tok[1] == 'F' ? 3 : 1;
	if (pfm_token(fp, tok, sizeof(tok), &line, &at) != 0 || pfm_dim(tok, &iw) != 0) {
		st = err_input(path, at, "bad width \"%s\" (1..%u)", tok, IMAGE_MAX_DIM);
		goto out;
	}
	if (pfm_token(fp, tok, sizeof(tok), &line, &at) != 0 || pfm_dim(tok, &ih) != 0) {
		st = err_input(path, at, "bad height \"%s\" (1..%u)", tok, IMAGE_MAX_DIM);
		goto out;
	}
	char *end = NULL;
	if (pfm_token(fp, tok, sizeof(tok), &line, &at) == 0)
		scale = strtod(tok, &end);
	if (scale == 0 || !end || *end || !(scale > -1e30 && scale < 1e30)) {
		st = err_input(path, at, "bad scale \"%s\" (non-zero; negative: little-endian)",
			       tok);
		goto out;
	}
	/* Compare with the file's size before asking the arena for it. */
	uint64_t need = (uint64_t)iw * ih * ch * 4;
	struct stat sb;
	long off = ftell(fp);
	if (off >= 0 && fstat(fileno(fp), &sb) == 0 && S_ISREG(sb.st_mode) &&
	    (uint64_t)sb.st_size - (uint64_t)off < need) {
		st = err_input(path, 0, "truncated: %ux%u needs %llu bytes of pixel data, file has %llu",
			       iw, ih, (unsigned long long)need, (unsigned long long)((uint64_t)sb.st_size - (uint64_t)off));
		goto out;
	}
	arena_temp t = arena_temp_begin(a);
	float *px = need / ch * 3 <= SIZE_MAX
			    ? arena_try_push(a, (size_t)iw * 3 * sizeof(float), ih, 16)
			    : NULL;
	if (!px) {
		st = err_fail(FAUST_EXIT_MEMORY, "%s: %ux%u floats do not fit the '%s' arena", path, iw,
			      ih, a->name);
		goto out;
	}
	st = pfm_pixels(fp, path, px, iw, ih, ch, scale < 0);
	if (st) {
		arena_temp_end(t);
		goto out;
	}
	*rgb = px;
	*w = iw;
	*h = ih;
out:
	fclose(fp);
	return st;
}
