/* shaders.h: the SPIR-V baked into the binary.
 *
 * The Makefile compiles every shaders/NAME.EXT to build/shaders/NAME_EXT.h
 * (an array NAME_EXT_spv) and lists them in shaders_all.h; this module
 * exposes them as a table. faust opens no shader file at run time.
 */
#ifndef FAUST_SHADERS_H
#define FAUST_SHADERS_H

#include <stddef.h>
#include <stdint.h>

struct shader_code {
	const char *name; /* "pt_rgen" */
	const uint32_t *words;
	size_t size; /* bytes */
};

/* NULL if no shader has that name. */
const struct shader_code *shader_find(const char *name);

#endif
