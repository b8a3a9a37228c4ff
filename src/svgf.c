/* svgf.c: the SVGF compute passes (see svgf.h). */
#include "svgf.h"

#include "err.h"
#include "shared.h"
#include "vkutil.h"

#include <string.h>

/* each kernel's a-trous shader, its taps' radius (in the shader) and
 * its specialization */
const struct svgf_kernel_desc svgf_kernels[] = {
	[SVGF_KERNEL_5X5] = {"svgf_atrous_comp", 2, false, false},
	[SVGF_KERNEL_3X3] = {"svgf_atrous_3x3_comp", 1, false, true},
	[SVGF_KERNEL_3X3_ONCE] = {"svgf_atrous_3x3_comp", 1, true, true},
};
_Static_assert(sizeof(svgf_kernels) / sizeof(svgf_kernels[0]) == SVGF_KERNEL_LAST + 1, "a shader for every kernel");

uint32_t
svgf_kernel_auto(VkPhysicalDeviceType type)
{
	return type == VK_PHYSICAL_DEVICE_TYPE_CPU ? SVGF_KERNEL_3X3_ONCE : SVGF_KERNEL_5X5;
}

uint32_t
svgf_iterations_auto(VkPhysicalDeviceType type)
{
	return type == VK_PHYSICAL_DEVICE_TYPE_CPU ? SVGF_ITERATIONS_CPU : SVGF_ITERATIONS_GPU;
}

bool
svgf_geo_copy(uint32_t geo, VkPhysicalDeviceType type)
{
	return geo == SVGF_GEO_AUTO ? type == VK_PHYSICAL_DEVICE_TYPE_CPU : geo == SVGF_GEO_COPY;
}

_Static_assert(SVGF_STEP_COUNT == SVGF_STEP_ATROUS0 + SV_MAX_ITERATIONS, "one set per a-trous iteration");

/* Colour and variance through the filter: the hard cases (test_svgf_hard)
 * feed 1e5 and 1e6 fireflies, above half's 65504, and check EMAs and the
 * a-trous step against fp32 references to 1e-5, below half's 4.9e-4. */
#define SVGF_WHY_FP32 "colour + variance: 1e6 fireflies and 1e-5 exactness of the hard cases need fp32"
/* The moments (svgf_moments.glsl): fp32 for luminance 1e4 with variance 1
 * (test_svgf) and the 1e-5 EMA tests; the mean only where it is not the
 * colour history's luminance. */
#define SVGF_WHY_VARIANCE "variance (1e4 +- 1, 1e-5 EMA tests: fp32); the mean is the colour history's luminance (equal alphas)"
#define SVGF_WHY_MOMENTS "mean and variance: fp32 (1e4 +- 1, 1e-5 EMA tests); the alphas differ or the history is filtered"

bool
svgf_mean_from_colour(const struct svgf_options *o)
{
	/* history_tap: the colour history is overwritten with filtered colour
	 * (svgf mode only; svgf_plan clamps it to the iterations) */
	bool filtered = o->mode == SVGF_MODE_SVGF && o->history_tap > 0 && o->iterations > 0;
	return o->color_alpha == o->moments_alpha && !filtered;
}

/* Channel c's images; names carry " indirect" for channel 1, so the
 * unsplit plan's names are unchanged. */
static int
channel_plan(struct svgf *s, struct gpumem *m, uint32_t c)
{
	struct svgf_channel *ch = &s->ch[c];
	const char *suffix = c == SVGF_CHANNEL_INDIRECT ? " indirect" : "";
	const VkImageUsageFlags st = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
	const VkFormat f32 = VK_FORMAT_R32G32B32A32_SFLOAT;
	uint32_t w = s->width, h = s->height;
	char name[GPUMEM_NAME_MAX];
	/* one colour history: the temporal pass reads it (at reprojected
	 * pixels); its output (written over the radiance: svgf_temporal.comp)
	 * is copied into it right after, the variance pass reads it there and
	 * the a-trous iteration history_tap, if any, writes its colour */
	snprintf(name, sizeof(name), "colour history%s", suffix);
	TRY(gpumem_image(m, name, GPUMEM_PASS_TEMPORAL, f32, w, h, st | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
			 &ch->hist[0]));
	gpumem_why(m, ch->hist[0], "colour, a: history length (fractional frames): the 1e-5 EMA and CPU-reference tests need fp32");
	ch->hist[1] = ch->hist[0];
	/* moments: one history, as the colour's: the temporal pass reads it
	 * (at reprojected pixels) while it writes this frame's, which is copied
	 * over it right after; the history length rides in the colour history's
	 * alpha */
	snprintf(name, sizeof(name), "moments history%s", suffix);
	VkFormat mf = s->mean_lum ? VK_FORMAT_R32_SFLOAT : VK_FORMAT_R32G32_SFLOAT;
	TRY(gpumem_image(m, name, GPUMEM_PASS_TEMPORAL, mf, w, h, st | VK_IMAGE_USAGE_TRANSFER_DST_BIT, &ch->mom[0]));
	gpumem_why(m, ch->mom[0], s->mean_lum ? SVGF_WHY_VARIANCE : SVGF_WHY_MOMENTS);
	ch->mom[1] = ch->mom[0];
	snprintf(name, sizeof(name), "moments (this frame)%s", suffix);
	TRY(gpumem_image(m, name, GPUMEM_PASS_TEMPORAL, mf, w, h, st, &ch->mom_new));
	gpumem_why(m, ch->mom_new, "the temporal pass's moments until they are copied over the history: as the history");
	gpumem_use(m, ch->mom_new, GPUMEM_AT_TEMPORAL, GPUMEM_AT_TEMPORAL, false);
	/* the variance pass writes ping[0]; a-trous k ping[(k+1)%2];
	 * remodulate reads the last one (temporal mode: the colour history,
	 * the temporal output; no ping images, 1x1 stand-ins for the sets) */
	bool svgf = s->o.mode == SVGF_MODE_SVGF;
	uint32_t pw = svgf ? w : 1, ph = svgf ? h : 1;
	snprintf(name, sizeof(name), "SVGF ping%s", suffix);
	TRY(gpumem_image(m, name, GPUMEM_PASS_ATROUS, f32, pw, ph, st, &ch->ping[0]));
	gpumem_why(m, ch->ping[0], SVGF_WHY_FP32);
	snprintf(name, sizeof(name), "SVGF pong%s", suffix);
	TRY(gpumem_image(m, name, GPUMEM_PASS_ATROUS, f32, pw, ph, st, &ch->ping[1]));
	gpumem_why(m, ch->ping[1], SVGF_WHY_FP32);
	/* fused, the last iteration's output is the remodulated image
	 * (s->remodulated is that ping: no image of its own), read by TAA or
	 * resolve */
	ch->final_ping = svgf ? ch->ping[s->o.iterations % 2] : ch->hist[0];
	if (svgf) {
		const uint32_t wr[2] = {GPUMEM_AT_VARIANCE | GPUMEM_AT_ATROUS, GPUMEM_AT_ATROUS};
		uint32_t rd[2] = {GPUMEM_AT_ATROUS, GPUMEM_AT_ATROUS};
		rd[s->o.iterations % 2] |= !s->fused ? GPUMEM_AT_REMODULATE
					     : s->o.taa ? GPUMEM_AT_TAA : GPUMEM_AT_RESOLVE | GPUMEM_AT_OUTPUT;
		for (uint32_t k = 0; k < 2; k++)
			gpumem_use(m, ch->ping[k], wr[k], rd[k], false);
	}
	if (s->o.readback) {
		snprintf(name, sizeof(name), "SVGF input copy%s", suffix);
		TRY(gpumem_image(m, name, GPUMEM_PASS_ATROUS, f32, w, h, st | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
				 &ch->snap_in));
	}
	return 0;
}

int
svgf_plan(struct svgf *s, struct gpumem *m, const struct svgf_options *o, uint32_t w, uint32_t h)
{
	memset(s, 0, sizeof(*s));
	s->o = *o;
	/* 0 means the paper's value (code that fills render_options by hand) */
	if (s->o.sigma_z == 0)
		s->o.sigma_z = SV_SIGMA_Z;
	if (s->o.sigma_n == 0)
		s->o.sigma_n = SV_SIGMA_N;
	if (s->o.sigma_l == 0)
		s->o.sigma_l = SV_SIGMA_L;
	if (s->o.firefly_k == 0)
		s->o.firefly_k = SV_FIREFLY_K;
	if (s->o.iterations > SV_MAX_ITERATIONS)
		s->o.iterations = SV_MAX_ITERATIONS;
	if (s->o.history_tap > s->o.iterations)
		s->o.history_tap = s->o.iterations;
	if (s->o.kernel < SVGF_KERNEL_FIRST || s->o.kernel > SVGF_KERNEL_LAST)
		s->o.kernel = SVGF_KERNEL_5X5; /* code that fills render_options by hand */
	s->width = w;
	s->height = h;
	s->channels = o->split ? 2 : 1;
	s->mean_lum = svgf_mean_from_colour(&s->o);
	/* remodulation in the last a-trous iteration where nothing reads the
	 * filtered illumination apart and one channel is filtered */
	s->fused = o->mode == SVGF_MODE_SVGF && s->o.iterations > 0 && !o->split && !o->readback && !o->test_input;
	/* the variance pass stores only the pixels it filters (about a third
	 * of the pass's time on lavapipe) where nothing reads its output apart
	 * (fused) and the colour history is the temporal output, unwritten
	 * before step 1 reads it there (history tap 0); test_svgf_hard's
	 * fused_remodulate checks the two paths agree */
	s->var_direct = s->fused && s->o.history_tap == 0 && svgf_kernels[s->o.kernel].var_direct;
	if (o->mode == SVGF_MODE_RAW)
		return 0;
	if (o->split && o->test_input)
		return err_fail(FAUST_EXIT_USAGE, "the SVGF test hook feeds one channel: not with split lighting");
	for (uint32_t c = 0; c < s->channels; c++)
		TRY(channel_plan(s, m, c));
	const VkImageUsageFlags st = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
	const VkFormat f32 = VK_FORMAT_R32G32B32A32_SFLOAT;
	s->geo = s->ch[0].ping[0]; /* a stand-in of the binding's format, never accessed */
	if (o->geo_copy && o->mode == SVGF_MODE_SVGF) {
		TRY(gpumem_image(m, "SVGF geometry copy", GPUMEM_PASS_ATROUS, f32, w, h, st, &s->geo));
		gpumem_why(m, s->geo, "decoded normal and depth as the taps compare them: fp32, the G-buffer's values exactly");
		gpumem_use(m, s->geo, GPUMEM_AT_VARIANCE, GPUMEM_AT_ATROUS, false);
		if (o->geo_optional)
			gpumem_optional(m, s->geo, "speed on CPUs: one load a tap for two and a decode (not planned over the budget)");
	}
	/* the G-buffer keeps no motion (gbuffer_motion.glsl derives it): the
	 * temporal pass stores what it derived where dump reads it */
	bool rb = o->readback || o->test_input;
	TRY(gpumem_image(m, "motion (readback)", GPUMEM_PASS_TEMPORAL, VK_FORMAT_R32G32_SFLOAT, rb ? w : 1, rb ? h : 1,
			 st, &s->motion));
	gpumem_why(m, s->motion, "the temporal pass's derived motion (px), for dump and the tests only: fp32");
	/* its own image, not the path tracer's: the radiance is dead after the
	 * temporal pass, and the plan gives its memory to whatever fits there;
	 * fused, the last a-trous iteration's ping (channel_plan) */
	if (s->fused) {
		s->remodulated = s->ch[0].final_ping;
	} else {
		TRY(gpumem_image(m, "remodulated", GPUMEM_PASS_OUTPUT, f32, w, h, st, &s->remodulated));
		gpumem_why(m, s->remodulated, "radiance (emitters up to 65504 and more) for resolve and readback: fp32");
		gpumem_use(m, s->remodulated, GPUMEM_AT_REMODULATE,
			   o->taa ? GPUMEM_AT_TAA : GPUMEM_AT_RESOLVE | GPUMEM_AT_OUTPUT, false);
	}
	if (!o->test_input && !o->readback)
		return 0;
	const VkMemoryPropertyFlags hv = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
	if (o->test_input)
		TRY(gpumem_buffer(m, "SVGF test input", GPUMEM_PASS_UNIFORM, (VkDeviceSize)w * h * 16,
				  VK_BUFFER_USAGE_TRANSFER_SRC_BIT, hv, 0, &s->test_staging));
	if (o->readback) {
		const VkImageUsageFlags cp = st | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
		TRY(gpumem_image(m, "SVGF iteration copy", GPUMEM_PASS_ATROUS, f32, w, h, cp, &s->snap_iter));
	}
	return gpumem_buffer(m, "SVGF test readback", GPUMEM_PASS_UNIFORM, (VkDeviceSize)w * h * 16,
			     VK_BUFFER_USAGE_TRANSFER_DST_BIT, hv, VK_MEMORY_PROPERTY_HOST_CACHED_BIT,
			     &s->test_readback);
}

static const VkDescriptorType binding_types[SV_B_COUNT] = {
	[SV_B_FRAME] = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,     [SV_B_RADIANCE] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[SV_B_GB_DEPTH] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,      [SV_B_GB_NORMAL] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[SV_B_GB_DEPTH_PREV] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, [SV_B_GB_NORMAL_PREV] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[SV_B_GB_ID] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,         [SV_B_GB_ID_PREV] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[SV_B_GB_GM] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[SV_B_HIST_PREV] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,  [SV_B_HIST_CUR] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[SV_B_MOM_PREV] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,   [SV_B_MOM_CUR] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[SV_B_IN] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,         [SV_B_OUT] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[SV_B_INSTANCES] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, [SV_B_MATERIALS] = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
	[SV_B_IN2] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,        [SV_B_GRAD_ALPHA] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[SV_B_GEO] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[SV_B_MOTION] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
};

/* What each step of a channel reads as SV_B_IN and writes as SV_B_OUT. */
static void
step_io(const struct svgf_channel *ch, uint32_t remodulated, uint32_t step, uint32_t *in, uint32_t *out)
{
	if (step == SVGF_STEP_TEMPORAL) {
		*in = ch->radiance; /* unread: the pass reads SV_B_RADIANCE */
		*out = ch->radiance; /* and writes its output over it */
	} else if (step == SVGF_STEP_VARIANCE) {
		*in = ch->hist[0]; /* the temporal output, as copied into the history */
		*out = ch->ping[0];
	} else if (step == SVGF_STEP_REMODULATE) {
		*in = ch->final_ping;
		*out = remodulated;
	} else {
		uint32_t k = step - SVGF_STEP_ATROUS0;
		*in = ch->ping[k % 2];
		*out = ch->ping[(k + 1) % 2]; /* fused, the last one is s->remodulated */
	}
}

/* Channel c's sets, one per slot and step. SV_B_IN2 (remodulate's second
 * input) is the last channel's final image: channel 0's own when unsplit. */
static void
channel_sets_write(struct svgf *s, struct gpu *g, struct gpumem *m, const struct gbuffer *gb,
		   const struct geom *geo, uint32_t c, const uint32_t uniforms[FRAME_LAG])
{
	const struct svgf_channel *ch = &s->ch[c];
	uint32_t in2 = s->ch[s->channels - 1].final_ping;
	for (uint32_t f = 0; f < FRAME_LAG; f++) {
		uint32_t p = (f + 1) % FRAME_LAG; /* the previous frame's slot */
		for (uint32_t step = 0; step < SVGF_STEP_COUNT; step++) {
			uint32_t in, out;
			step_io(ch, s->remodulated, step, &in, &out);
			/* this frame's surface until the temporal pass copies it over the kept one */
			uint32_t cur = step == SVGF_STEP_TEMPORAL ? GB_NEW : GB_KEPT;
			const uint32_t res_of[SV_B_COUNT] = {
				[SV_B_FRAME] = uniforms[f],     [SV_B_RADIANCE] = ch->radiance,
				[SV_B_GB_DEPTH] = gb->depth[cur], [SV_B_GB_NORMAL] = gb->normal[cur],
				[SV_B_GB_DEPTH_PREV] = gb->depth[GB_KEPT], [SV_B_GB_NORMAL_PREV] = gb->normal[GB_KEPT],
				[SV_B_GB_ID] = gb->id[cur],       [SV_B_GB_ID_PREV] = gb->id[GB_KEPT],
				[SV_B_GB_GM] = gb->gm,
				[SV_B_HIST_PREV] = ch->hist[p], [SV_B_HIST_CUR] = ch->hist[f],
				[SV_B_MOM_PREV] = ch->mom[p],
				[SV_B_MOM_CUR] = step == SVGF_STEP_TEMPORAL ? ch->mom_new : ch->mom[f],
				[SV_B_IN] = in,                 [SV_B_OUT] = out,
				[SV_B_INSTANCES] = geo->instances[f], [SV_B_MATERIALS] = geo->materials[f],
				[SV_B_IN2] = in2,               [SV_B_GRAD_ALPHA] = s->grad_alpha,
				[SV_B_GEO] = s->geo,
				[SV_B_MOTION] = s->motion,
			};
			vkutil_set_write_res(g, m, ch->sets[f][step], binding_types, SV_B_COUNT, res_of, VK_NULL_HANDLE, NULL);
		}
	}
}

static int
descriptors_create(struct svgf *s, struct gpu *g, struct gpumem *m, const struct gbuffer *gb,
		   const struct geom *geo, const uint32_t uniforms[FRAME_LAG])
{
	TRY(vkutil_set_layout_create(g, binding_types, SV_B_COUNT, VK_SHADER_STAGE_COMPUTE_BIT, &s->set_layout));
	TRY(vkutil_pipeline_layout_create(g, s->set_layout, sizeof(struct SvgfPush), VK_SHADER_STAGE_COMPUTE_BIT,
					  &s->layout));
	const uint32_t per_channel = FRAME_LAG * SVGF_STEP_COUNT;
	TRY(vkutil_pool_create(g, binding_types, SV_B_COUNT, s->channels * per_channel, &s->pool));
	for (uint32_t c = 0; c < s->channels; c++) {
		TRY(vkutil_sets_allocate(g, s->pool, s->set_layout, per_channel, &s->ch[c].sets[0][0]));
		channel_sets_write(s, g, m, gb, geo, c, uniforms);
	}
	return 0;
}

int
svgf_create(struct svgf *s, struct gpu *g, struct gpumem *m, const struct gbuffer *gb, const struct geom *geo,
	    const uint32_t radiance[SVGF_MAX_CHANNELS], uint32_t grad_alpha, const uint32_t uniforms[FRAME_LAG])
{
	if (s->o.mode == SVGF_MODE_RAW)
		return 0;
	s->grad_alpha = grad_alpha;
	for (uint32_t c = 0; c < s->channels; c++)
		s->ch[c].radiance = radiance[c];
	if (s->o.test_input)
		s->test_map = gpumem_get(m, s->test_staging)->map;
	s->gm = m;
	s->gb = gb;
	if (s->o.geo_copy && gpumem_get(m, s->geo)->dropped) { /* over the budget with it: read the G-buffer */
		s->o.geo_copy = false;
		s->geo = s->ch[0].ping[0];
	}
	TRY(descriptors_create(s, g, m, gb, geo, uniforms));
	/* the paper's sigma_n takes seven squarings instead of pow: known at
	 * pipeline creation, the other branch is compiled out (on lavapipe a
	 * run-time branch costs a fifth of the a-trous time) */
	const struct svgf_kernel_desc *k = &svgf_kernels[s->o.kernel];
	const VkBool32 sc[4] = {s->o.sigma_n == SV_SIGMA_N, k->var_once, s->o.geo_copy, s->mean_lum};
	const VkSpecializationMapEntry entries[4] = {{SV_SC_SIGMA_N_PAPER, 0, sizeof(VkBool32)},
						     {SV_SC_VAR_ONCE, sizeof(VkBool32), sizeof(VkBool32)},
						     {SV_SC_GEO_COPY, 2 * sizeof(VkBool32), sizeof(VkBool32)},
						     {SV_SC_MEAN_LUM, 3 * sizeof(VkBool32), sizeof(VkBool32)}};
	const VkSpecializationInfo spec = {4, entries, sizeof(sc), sc};
	TRY(vkutil_compute_pipeline(g, "svgf_temporal_comp", s->layout, &spec, &s->temporal));
	TRY(vkutil_compute_pipeline(g, "svgf_remodulate_comp", s->layout, &spec, &s->remodulate));
	if (s->o.mode == SVGF_MODE_SVGF) {
		TRY(vkutil_compute_pipeline(g, "svgf_variance_comp", s->layout, &spec, &s->variance));
		TRY(vkutil_compute_pipeline(g, k->shader, s->layout, &spec, &s->atrous));
	}
	return 0;
}

static void
compute_barrier(VkCommandBuffer cmd)
{
	vkutil_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
		VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
}

void
svgf_record_test_upload(struct svgf *s, struct gpumem *m, VkCommandBuffer cmd, uint32_t radiance)
{
	const VkPipelineStageFlags sh = m->g->trace_stages; /* the tracer's, and compute */
	vkutil_barrier(cmd, sh, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
		VK_ACCESS_TRANSFER_WRITE_BIT);
	vkutil_copy_buffer_to_image(cmd, gpumem_get(m, s->test_staging)->buffer, gpumem_get(m, radiance)->image,
				    VK_IMAGE_LAYOUT_GENERAL, s->width, s->height);
	vkutil_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, sh,
		VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
}

static void
dispatch(struct svgf *s, VkCommandBuffer cmd, VkPipeline pipe, VkDescriptorSet set, const struct SvgfPush *p)
{
	vkutil_dispatch(cmd, pipe, s->layout, set, p, sizeof(*p), s->width, s->height);
}

/* copies images src[i] over dst[i] between compute passes (readback
 * snapshots; the histories and the kept surface after the temporal pass),
 * one barrier before all and one after */
static void
copy_images(struct svgf *s, struct gpumem *m, VkCommandBuffer cmd, const uint32_t *src, const uint32_t *dst, uint32_t n)
{
	const VkPipelineStageFlags sh = m->g->trace_stages | VK_PIPELINE_STAGE_TRANSFER_BIT;
	vkutil_barrier(cmd, sh, VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
		VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT);
	for (uint32_t i = 0; i < n; i++)
		vkutil_copy_image(cmd, gpumem_get(m, src[i])->image, gpumem_get(m, dst[i])->image, s->width, s->height);
	vkutil_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
		VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
}

static void
snapshot(struct svgf *s, struct gpumem *m, VkCommandBuffer cmd, uint32_t src, uint32_t dst)
{
	copy_images(s, m, cmd, &src, &dst, 1);
}

void
svgf_record(struct svgf *s, VkCommandBuffer cmd, uint32_t slot, VkQueryPool q, const uint32_t ts[SVGF_TIMER_COUNT])
{
	const VkPipelineStageFlags stage = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
	if (s->o.mode == SVGF_MODE_RAW) {
		for (uint32_t i = 0; i < SVGF_TIMER_COUNT; i++)
			vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, q, ts[i]);
		return;
	}
	bool svgf = s->o.mode == SVGF_MODE_SVGF;
	struct svgf_channel *ch = s->ch;
	uint32_t n = s->channels;
	for (uint32_t c = 0; s->o.readback && c < n; c++)
		snapshot(s, s->gm, cmd, ch[c].radiance, ch[c].snap_in);
	gpumem_acquire(s->gm, cmd, GPUMEM_STEP_TEMPORAL);
	/* each pass once per channel, channels between one pair of barriers
	 * (they share only the read-only G-buffer).
	 * p.z, p.w: sigma_z, sigma_l; q.z: sigma_n's bits (the shader squares
	 * 7 times for the paper's 128, else calls pow); q.w: the firefly K's */
	struct SvgfPush p = {{s->o.color_alpha, s->o.moments_alpha, s->o.sigma_z, s->o.sigma_l}, {0, 0, 0, 0}};
	memcpy(&p.q[2], &s->o.sigma_n, sizeof(float));
	memcpy(&p.q[3], &s->o.firefly_k, sizeof(float)); /* the temporal pass's; the others ignore it */
	p.q[0] = (s->filtered > 0 ? SV_FLAG_HISTORY : 0) | (s->o.gradients ? SV_FLAG_GRADIENTS : 0) |
		 (s->o.readback || s->o.test_input ? SV_FLAG_WRITE_MOTION : 0);
	/* the firefly clamp's scales first (svgf_temporal.comp) */
	p.q[0] |= SV_FLAG_FIREFLY;
	for (uint32_t c = 0; c < n; c++)
		dispatch(s, cmd, s->temporal, ch[c].sets[slot][SVGF_STEP_TEMPORAL], &p);
	compute_barrier(cmd);
	p.q[0] &= ~SV_FLAG_FIREFLY;
	for (uint32_t c = 0; c < n; c++)
		dispatch(s, cmd, s->temporal, ch[c].sets[slot][SVGF_STEP_TEMPORAL], &p);
	/* the histories from this frame's values (the colour unfiltered; the
	 * a-trous iteration history_tap may overwrite it) and this frame's
	 * surface over the kept one, copied once the pass that reads them is
	 * done with them: what follows reads them there */
	const struct gbuffer *gb = s->gb;
	uint32_t src[2 * SVGF_MAX_CHANNELS + 3] = {gb->depth[GB_NEW], gb->normal[GB_NEW], gb->id[GB_NEW]};
	uint32_t dst[2 * SVGF_MAX_CHANNELS + 3] = {gb->depth[GB_KEPT], gb->normal[GB_KEPT], gb->id[GB_KEPT]};
	uint32_t copies = 3;
	for (uint32_t c = 0; c < n; c++) {
		src[copies] = ch[c].radiance;
		dst[copies++] = ch[c].hist[0];
		src[copies] = ch[c].mom_new;
		dst[copies++] = ch[c].mom[0];
	}
	copy_images(s, s->gm, cmd, src, dst, copies);
	vkCmdWriteTimestamp(cmd, stage, q, ts[SVGF_TIMER_TEMPORAL]);
	if (svgf) {
		gpumem_acquire(s->gm, cmd, GPUMEM_STEP_VARIANCE);
		compute_barrier(cmd);
		/* the history holds the length already (the copy above) */
		p.q[0] = s->var_direct ? SV_FLAG_VAR_DIRECT : 0;
		for (uint32_t c = 0; c < n; c++)
			dispatch(s, cmd, s->variance, ch[c].sets[slot][SVGF_STEP_VARIANCE], &p);
	}
	vkCmdWriteTimestamp(cmd, stage, q, ts[SVGF_TIMER_VARIANCE]);
	if (svgf)
		gpumem_acquire(s->gm, cmd, GPUMEM_STEP_ATROUS);
	for (uint32_t k = 0; svgf && k < s->o.iterations; k++) {
		compute_barrier(cmd);
		bool final = s->fused && k + 1 == s->o.iterations;
		p.q[0] = (k + 1 == s->o.history_tap ? SV_FLAG_WRITE_HIST : 0) | (s->o.lum_centre ? SV_FLAG_LUM_CENTRE : 0) |
			 (final ? SV_FLAG_FINAL | SV_FLAG_REMODULATE : 0) | (k == 0 && s->var_direct ? SV_FLAG_VAR_DIRECT : 0);
		p.q[1] = 1u << k;
		for (uint32_t c = 0; c < n; c++)
			dispatch(s, cmd, s->atrous, ch[c].sets[slot][SVGF_STEP_ATROUS0 + k], &p);
		if (s->o.readback && k + 1 == s->o.snap_iteration)
			snapshot(s, s->gm, cmd, ch[0].ping[(k + 1) % 2], s->snap_iter);
	}
	vkCmdWriteTimestamp(cmd, stage, q, ts[SVGF_TIMER_ATROUS]);
	gpumem_acquire(s->gm, cmd, GPUMEM_STEP_REMODULATE);
	if (!s->fused) {
		compute_barrier(cmd);
		p.q[0] = (s->o.test_input ? 0 : SV_FLAG_REMODULATE) | (n > 1 ? SV_FLAG_SPLIT : 0);
		p.q[1] = 0;
		dispatch(s, cmd, s->remodulate, ch[0].sets[slot][SVGF_STEP_REMODULATE], &p);
	}
	vkCmdWriteTimestamp(cmd, stage, q, ts[SVGF_TIMER_REMODULATE]);
	s->filtered++;
}

void
svgf_reset(struct svgf *s)
{
	s->filtered = 0;
}

int
svgf_read(struct svgf *s, struct gpu *g, struct gpumem *m, VkCommandPool pool, uint32_t image, const float **out)
{
	if (!s->o.test_input && !s->o.readback)
		return err_fail(FAUST_EXIT_USAGE, "svgf_read needs the test hook or readback");
	VkCommandBuffer cmd;
	TRY(gpu_begin_once(g, pool, &cmd));
	vkutil_barrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
		VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
	struct gpumem_res *img = gpumem_get(m, image);
	VkBuffer buf = gpumem_get(m, s->test_readback)->buffer;
	vkutil_copy_image_to_buffer(cmd, img->image, buf, img->width, img->height);
	vkutil_buffer_barrier(cmd, buf, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
			      VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
	TRY(gpu_end_once(g, pool, cmd));
	*out = gpumem_get(m, s->test_readback)->map;
	return 0;
}

void
svgf_destroy(struct svgf *s, struct gpu *g)
{
	VkPipeline *pipes[] = {&s->temporal, &s->variance, &s->atrous, &s->remodulate};
	for (uint32_t i = 0; i < ARRAY_SIZE(pipes); i++)
		vkutil_pipeline_destroy(g, pipes[i]);
	vkutil_layouts_destroy(g, &s->pool, &s->layout, &s->set_layout);
}
