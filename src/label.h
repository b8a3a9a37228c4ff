/* label.h: a 5x7 bitmap font for short labels burnt into output images
 * (render --compare): A-Z, 0-9, space and a few signs, scaled by whole
 * pixels. Lower case is drawn as upper case; other characters as blanks.
 * Does not: allocate, or know any image format (the caller paints).
 */
#ifndef FAUST_LABEL_H
#define FAUST_LABEL_H

#include <stdbool.h>
#include <stdint.h>

/* Size of text at scale s (each font pixel s x s): 6 columns a character, 7 rows. */
uint32_t label_width(const char *text, uint32_t s);
uint32_t label_height(uint32_t s);
/* Whether pixel (x, y) of text's box at scale s is ink. */
bool label_ink(const char *text, uint32_t s, uint32_t x, uint32_t y);

#endif
