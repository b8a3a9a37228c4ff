/* scene.c: opening a scene by name, and what a scene calls for (see scene.h). */
#include "scene.h"

#include <string.h>

int
scene_open(arena *a, const char *spec, struct scene *out)
{
	if (!spec || strcmp(spec, "builtin:cornell") == 0) {
		scene_builtin_cornell(a, out);
		return 0;
	}
	return scene_load(a, spec, out);
}

void
scene_features_of(const struct scene *s, struct scene_features *f)
{
	memset(f, 0, sizeof(*f));
	for (uint32_t i = 0; i < s->mesh_count; i++)
		f->unique_triangles += s->meshes[i].triangle_count;
	for (uint32_t i = 0; i < s->instance_count; i++) {
		const struct scene_instance *in = &s->instances[i];
		const struct scene_material *mt = &s->materials[in->material];
		bool emits = scene_material_emits(mt);
		bool moves = in->anim.kind != SCENE_ANIM_NONE;
		f->mirrors |= mt->type == SCENE_MAT_MIRROR;
		f->emissive |= emits;
		f->instances_moving |= moves;
		f->lights_moving |= emits && moves;
		f->emission_keyed |= emits && mt->emit_key_count > 0;
		f->triangles += s->meshes[in->mesh].triangle_count;
	}
	f->camera_moving = s->camera.anim.kind != SCENE_ANIM_NONE;
	f->anything_moving = f->instances_moving || f->camera_moving;
}
