/* shaders.c: the table of baked-in SPIR-V (see shaders.h). */
#include "shaders.h"

#include <string.h>

#include "shaders_all.h"

static const struct shader_code table[] = {
#define X(id) {#id, id##_spv, sizeof(id##_spv)},
	SHADER_LIST(X)
#undef X
};

const struct shader_code *
shader_find(const char *name)
{
	for (size_t i = 0; i < sizeof(table) / sizeof(table[0]); i++)
		if (strcmp(table[i].name, name) == 0)
			return &table[i];
	return NULL;
}
