/* text.h: a line-oriented tokenizer over a memory buffer.
 *
 * Tokens are runs of non-blank bytes, or double-quoted strings that may hold
 * spaces; a comment character (or none) ends a line's tokens. Line numbers
 * are counted for messages ("name:line: what", FAUST_EXIT_INPUT). Used by the
 * OFF, OBJ and PLY-header readers (mesh_*.c) and the scene parser.
 * Does not: allocate, copy or NUL-terminate tokens (a token points into the
 * buffer, which need not end in NUL), or know any file format.
 * Lifetime: a struct text_reader lives as long as its buffer; nothing to free.
 */
#ifndef FAUST_TEXT_H
#define FAUST_TEXT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* A line-oriented reader over a buffer that need not end in NUL. */
struct text_reader {
	const uint8_t *p, *end;
	const char *name; /* for messages */
	int line;         /* of the current token, 1-based */
	char comment;     /* '#' or 0 */
};

void text_init(struct text_reader *t, const char *name, const uint8_t *data, size_t size,
		    char comment);
/* Next token on the current line; false at the end of the line (or file).
 * A token in double quotes may hold spaces (quotes not included). */
bool text_token(struct text_reader *t, const char **tok, size_t *len);
/* Skips the rest of the line; false when no line is left. */
bool text_next_line(struct text_reader *t);
/* Whether the current line has another token (not consumed). */
bool text_more(struct text_reader *t);
/* Parse tokens; on failure print "name:line: <what>: ..." and return
 * FAUST_EXIT_INPUT. Floats must be finite. */
int text_float(struct text_reader *t, const char *what, float *out);
int text_uint(struct text_reader *t, const char *what, uint64_t max, uint64_t *out);
/* Token to number without messages: 0 on success. */
int text_tok_float(const char *tok, size_t len, double *out);
int text_tok_int(const char *tok, size_t len, int64_t *out);
/* Whether the token equals the C string s. */
bool text_tok_is(const char *tok, size_t len, const char *s);

#endif
