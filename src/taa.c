/* taa.c: the TAA pass (see taa.h). */
#include "taa.h"

#include "err.h"
#include "pt.h"
#include "shared.h"

#include <string.h>

int
taa_plan(struct taa *t, struct gpumem *m, bool enabled, uint32_t w, uint32_t h)
{
	memset(t, 0, sizeof(*t));
	t->enabled = enabled;
	t->width = w;
	t->height = h;
	if (!enabled)
		return 0;
	for (uint32_t f = 0; f < FRAME_LAG; f++) {
		char name[GPUMEM_NAME_MAX];
		snprintf(name, sizeof(name), "TAA history [%u]", f);
		/* rgba16f: the history is a display image (clamped to 65504), not a sum */
		TRY(gpumem_image(m, name, GPUMEM_PASS_TAA, VK_FORMAT_R16G16B16A16_SFLOAT, w, h,
				 VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, &t->hist[f]));
	}
	return 0;
}

static const VkDescriptorType binding_types[TAA_B_COUNT] = {
	[TAA_B_FRAME] = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,    [TAA_B_IN] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[TAA_B_DM] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,        [TAA_B_HIST_PREV] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
	[TAA_B_HIST_CUR] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,  [TAA_B_OUT] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
};

static void
sets_write(struct taa *t, struct gpu *g, struct gpumem *m, const struct gbuffer *gb, uint32_t input,
	   uint32_t output, const uint32_t uniforms[FRAME_LAG])
{
	for (uint32_t f = 0; f < FRAME_LAG; f++) {
		uint32_t p = (f + 1) % FRAME_LAG; /* the previous frame's slot */
		const uint32_t res_of[TAA_B_COUNT] = {
			[TAA_B_FRAME] = uniforms[f],    [TAA_B_IN] = input,           [TAA_B_DM] = gb->dm[f],
			[TAA_B_HIST_PREV] = t->hist[p], [TAA_B_HIST_CUR] = t->hist[f], [TAA_B_OUT] = output,
		};
		VkWriteDescriptorSet w[TAA_B_COUNT];
		VkDescriptorBufferInfo bi;
		VkDescriptorImageInfo ii[TAA_B_COUNT];
		for (uint32_t i = 0; i < TAA_B_COUNT; i++) {
			struct gpumem_res *r = gpumem_get(m, res_of[i]);
			w[i] = (VkWriteDescriptorSet){VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
			w[i].dstSet = t->sets[f];
			w[i].dstBinding = i;
			w[i].descriptorCount = 1;
			w[i].descriptorType = binding_types[i];
			if (i == TAA_B_FRAME) {
				bi = (VkDescriptorBufferInfo){r->buffer, 0, VK_WHOLE_SIZE};
				w[i].pBufferInfo = &bi;
			} else {
				ii[i] = (VkDescriptorImageInfo){VK_NULL_HANDLE, r->view, VK_IMAGE_LAYOUT_GENERAL};
				w[i].pImageInfo = &ii[i];
			}
		}
		vkUpdateDescriptorSets(g->device, TAA_B_COUNT, w, 0, NULL);
	}
}

int
taa_create(struct taa *t, struct gpu *g, struct gpumem *m, const struct gbuffer *gb, uint32_t input, uint32_t output,
	   const uint32_t uniforms[FRAME_LAG])
{
	if (!t->enabled)
		return 0;
	VkDescriptorSetLayoutBinding b[TAA_B_COUNT];
	for (uint32_t i = 0; i < TAA_B_COUNT; i++)
		b[i] = (VkDescriptorSetLayoutBinding){i, binding_types[i], 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL};
	VkDescriptorSetLayoutCreateInfo lci = {VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
	lci.bindingCount = TAA_B_COUNT;
	lci.pBindings = b;
	VK_CHECK(vkCreateDescriptorSetLayout(g->device, &lci, &g->alloc, &t->set_layout));
	VkPushConstantRange pc = {VK_SHADER_STAGE_COMPUTE_BIT, 0, 4 * sizeof(uint32_t)};
	VkPipelineLayoutCreateInfo plci = {VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
	plci.setLayoutCount = 1;
	plci.pSetLayouts = &t->set_layout;
	plci.pushConstantRangeCount = 1;
	plci.pPushConstantRanges = &pc;
	VK_CHECK(vkCreatePipelineLayout(g->device, &plci, &g->alloc, &t->layout));
	VkDescriptorPoolSize sizes[] = {
		{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, FRAME_LAG},
		{VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, (TAA_B_COUNT - 1) * FRAME_LAG},
	};
	VkDescriptorPoolCreateInfo pci = {VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
	pci.maxSets = FRAME_LAG;
	pci.poolSizeCount = ARRAY_SIZE(sizes);
	pci.pPoolSizes = sizes;
	VK_CHECK(vkCreateDescriptorPool(g->device, &pci, &g->alloc, &t->pool));
	VkDescriptorSetLayout layouts[FRAME_LAG];
	for (uint32_t f = 0; f < FRAME_LAG; f++)
		layouts[f] = t->set_layout;
	VkDescriptorSetAllocateInfo sai = {VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
	sai.descriptorPool = t->pool;
	sai.descriptorSetCount = FRAME_LAG;
	sai.pSetLayouts = layouts;
	VK_CHECK(vkAllocateDescriptorSets(g->device, &sai, t->sets));
	sets_write(t, g, m, gb, input, output, uniforms);
	return pt_compute_pipeline(g, "taa_comp", t->layout, NULL, &t->pipeline);
}

void
taa_record(struct taa *t, VkCommandBuffer cmd, uint32_t slot)
{
	if (!t->enabled)
		return;
	uint32_t push[4] = {t->filtered > 0 ? TAA_FLAG_HISTORY : 0, 0, 0, 0};
	vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, t->pipeline);
	vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, t->layout, 0, 1, &t->sets[slot], 0, NULL);
	vkCmdPushConstants(cmd, t->layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(push), push);
	vkCmdDispatch(cmd, (t->width + PT_WORKGROUP_X - 1) / PT_WORKGROUP_X, (t->height + PT_WORKGROUP_Y - 1) / PT_WORKGROUP_Y,
		      1);
	t->filtered++;
}

void
taa_reset(struct taa *t)
{
	t->filtered = 0;
}

void
taa_destroy(struct taa *t, struct gpu *g)
{
	if (t->pipeline)
		vkDestroyPipeline(g->device, t->pipeline, &g->alloc);
	if (t->pool)
		vkDestroyDescriptorPool(g->device, t->pool, &g->alloc);
	if (t->layout)
		vkDestroyPipelineLayout(g->device, t->layout, &g->alloc);
	if (t->set_layout)
		vkDestroyDescriptorSetLayout(g->device, t->set_layout, &g->alloc);
	t->pipeline = VK_NULL_HANDLE;
	t->pool = VK_NULL_HANDLE;
	t->layout = VK_NULL_HANDLE;
	t->set_layout = VK_NULL_HANDLE;
}
