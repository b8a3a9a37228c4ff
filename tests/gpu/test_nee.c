/* test_nee.c: next event estimation against the raw path tracer, on
 * lavapipe with the validation layer on (any validation error fails).
 *
 * - unbiased: converged NEE and raw renders of the built-in Cornell box agree
 *   per 2x2-pixel block (8x6 blocks at 16x12) within 5 combined standard
 *   errors (SE from the spread of per-frame block means), 5 not 4: raw's samples on the ceiling are heavy-tailed (two
 *   raw renders of 16384 spp differ by 20% per pixel there), so the spread
 *   of 256 frames underestimates their SE; and the whole-image means agree
 *   within 4 SE (SE from the per-frame image means). Counting the light
 *   twice (MIS weight 1 on BSDF hits) fails both: checked by hand.
 * - lower variance: at equal spp the per-pixel per-frame variance of NEE,
 *   averaged over the image, is at least 10x lower (measured 24x) than raw's.
 */
#include "support.h"

#include "gpu.h"
#include "mem.h"
#include "renderer.h"
#include "scene.h"
#include "shared.h"

#include <stdlib.h>
#include <string.h>

enum { W = 16, H = 12, BW = 2, BH = 2, NBX = W / BW, NBY = H / BH, FRAMES = 256, SPP = 16, BOUNCES = 4 };

static struct mem mem;
static struct gpu gpu;

struct stats {
	double block_sum[NBX * NBY][3], block_sq[NBX * NBY][3]; /* over frames, of per-frame block means */
	double pix_sum[W * H][3], pix_sq[W * H][3];             /* over frames, per pixel */
	double image_sq;                                        /* over frames, of the per-frame image mean squared */
};

static int
render_stats(bool nee, struct stats *out)
{
	memset(out, 0, sizeof(*out));
	arena_temp t = arena_temp_begin(&mem.permanent);
	struct scene s;
	scene_builtin_cornell(&mem.permanent, &s);
	struct render_options o;
	memset(&o, 0, sizeof(o));
	o.width = W;
	o.height = H;
	o.spp = SPP;
	o.bounces = BOUNCES;
	o.nee = nee;
	/* pixel centres: at 16x12 most pixels hold an edge, whose spread over
	 * the pixel (the box filter's) NEE does not lower and would swamp the
	 * light transport's variance this test compares */
	o.pixel_filter = PIXEL_FILTER_NONE;
	struct renderer r;
	int st = renderer_create(&r, &gpu, &mem, &s, &o);
	for (uint32_t f = 0; f < FRAMES && st == 0; f++) {
		st = renderer_frame(&r, 0.0, 0.0);
		const float *hdr;
		if (st == 0)
			st = renderer_read_radiance(&r, &hdr);
		if (st != 0)
			break;
		double blk[NBX * NBY][3] = {{0}};
		for (uint32_t y = 0; y < H; y++)
			for (uint32_t x = 0; x < W; x++)
				for (int c = 0; c < 3; c++) {
					double v = hdr[(y * W + x) * 4 + (uint32_t)c];
					out->pix_sum[y * W + x][c] += v;
					out->pix_sq[y * W + x][c] += v * v;
					blk[(y / BH) * NBX + x / BW][c] += v / (BW * BH);
				}
		double img = 0;
		for (uint32_t b = 0; b < NBX * NBY; b++)
			for (int c = 0; c < 3; c++)
				img += blk[b][c] / (NBX * NBY * 3);
		out->image_sq += img * img;
		for (uint32_t b = 0; b < NBX * NBY; b++)
			for (int c = 0; c < 3; c++) {
				out->block_sum[b][c] += blk[b][c];
				out->block_sq[b][c] += blk[b][c] * blk[b][c];
			}
	}
	if (st == 0 || r.init_done)
		renderer_destroy(&r);
	arena_temp_end(t);
	return st;
}

static struct stats raw, nee;
static int rendered;

static void
ensure_rendered(void)
{
	if (rendered)
		return;
	rendered = render_stats(false, &raw) == 0 && render_stats(true, &nee) == 0 ? 1 : -1;
}

/* mean and standard error of the mean over FRAMES samples */
static void
mean_se(double sum, double sq, double *mean, double *se)
{
	*mean = sum / FRAMES;
	double var = (sq - sum * sum / FRAMES) / (FRAMES - 1);
	*se = sqrt(fmax(var, 0) / FRAMES);
}

TEST(nee_agrees_with_raw_per_block)
{
	ensure_rendered();
	CHECK(rendered == 1, "render failed");
	if (rendered != 1)
		return;
	int bad = 0;
	double worst = 0, sum_r = 0, sum_n = 0;
	for (uint32_t b = 0; b < NBX * NBY; b++)
		for (int c = 0; c < 3; c++) {
			double mr, sr, mn, sn;
			mean_se(raw.block_sum[b][c], raw.block_sq[b][c], &mr, &sr);
			mean_se(nee.block_sum[b][c], nee.block_sq[b][c], &mn, &sn);
			sum_r += mr;
			sum_n += mn;
			double se = sqrt(sr * sr + sn * sn);
			double z = se > 0 ? fabs(mr - mn) / se : (mr == mn ? 0 : 1e9);
			if (z > worst)
				worst = z;
			if (z > 5.0) {
				bad++;
				printf("    block %u channel %d: raw %.5f +- %.5f, nee %.5f +- %.5f (%.1f SE)\n", b, c, mr,
				       sr, mn, sn, z);
			}
		}
	printf("    image mean raw %.5f nee %.5f; worst block %.2f SE\n", sum_r / (NBX * NBY * 3),
	       sum_n / (NBX * NBY * 3), worst);
	CHECK(bad == 0, "%d of %d block channels differ by more than 5 SE", bad, NBX * NBY * 3);
	/* the whole image: per-frame image means are the mean of the blocks' */
	double ir = 0, irq = 0, in = 0, inq = 0;
	for (uint32_t b = 0; b < NBX * NBY; b++)
		for (int c = 0; c < 3; c++) {
			ir += raw.block_sum[b][c];
			in += nee.block_sum[b][c];
		}
	irq = raw.image_sq;
	inq = nee.image_sq;
	double k = NBX * NBY * 3;
	double mr, sr, mn, sn;
	mean_se(ir / k, irq, &mr, &sr);
	mean_se(in / k, inq, &mn, &sn);
	printf("    image: raw %.5f +- %.5f, nee %.5f +- %.5f\n", mr, sr, mn, sn);
	CHECK(fabs(mr - mn) <= 4.0 * sqrt(sr * sr + sn * sn), "image means differ by more than 4 SE");
	CHECK(sum_n > 0.01 * NBX * NBY * 3, "NEE image is black");
}

TEST(nee_has_lower_variance_than_raw)
{
	ensure_rendered();
	CHECK(rendered == 1, "render failed");
	if (rendered != 1)
		return;
	double vr = 0, vn = 0;
	for (uint32_t p = 0; p < W * H; p++)
		for (int c = 0; c < 3; c++) {
			double m, se;
			mean_se(raw.pix_sum[p][c], raw.pix_sq[p][c], &m, &se);
			vr += se * se * FRAMES;
			mean_se(nee.pix_sum[p][c], nee.pix_sq[p][c], &m, &se);
			vn += se * se * FRAMES;
		}
	printf("    mean per-pixel variance at %d spp: raw %.5g, nee %.5g (%.1fx lower)\n", SPP, vr / (W * H * 3),
	       vn / (W * H * 3), vr / vn);
	CHECK(vn * 10.0 < vr, "NEE variance %.4g is not 10x below raw's %.4g", vn, vr);
}

int
main(void)
{
	if (test_gpu_open(&mem, 512, &gpu) != 0)
		return 1;
	RUN(nee_agrees_with_raw_per_block);
	RUN(nee_has_lower_variance_than_raw);
	return test_gpu_close(&mem, &gpu, "test_nee");
}
