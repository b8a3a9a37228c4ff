/* text.c: the line-oriented tokenizer the mesh and scene readers share (see text.h). */
#include "text.h"

#include "err.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void
text_init(struct text_reader *t, const char *name, const uint8_t *data, size_t size, char comment)
{
	t->p = data;
	t->end = data + size;
	t->name = name;
	t->line = 1;
	t->comment = comment;
}

static bool
is_blank(uint8_t c)
{
	return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

static void
skip_blanks(struct text_reader *t)
{
	while (t->p < t->end && is_blank(*t->p))
		t->p++;
}

bool
text_more(struct text_reader *t)
{
	skip_blanks(t);
	return t->p < t->end && *t->p != '\n' && !(t->comment && *t->p == (uint8_t)t->comment);
}

bool
text_token(struct text_reader *t, const char **tok, size_t *len)
{
	if (!text_more(t)) {
		*tok = "";
		*len = 0;
		return false;
	}
	if (*t->p == '"') {
		const uint8_t *s = ++t->p;
		while (t->p < t->end && *t->p != '"' && *t->p != '\n')
			t->p++;
		*tok = (const char *)s;
		*len = (size_t)(t->p - s);
		if (t->p < t->end && *t->p == '"')
			t->p++;
		return true;
	}
	const uint8_t *s = t->p;
	while (t->p < t->end && !is_blank(*t->p) && *t->p != '\n')
		t->p++;
	*tok = (const char *)s;
	*len = (size_t)(t->p - s);
	return true;
}

bool
text_next_line(struct text_reader *t)
{
	while (t->p < t->end && *t->p != '\n')
		t->p++;
	if (t->p >= t->end)
		return false;
	t->p++;
	if (t->p >= t->end)
		return false; /* no line after the last newline: messages name the last one */
	t->line++;
	return true;
}

bool
text_tok_is(const char *tok, size_t len, const char *s)
{
	return strlen(s) == len && memcmp(tok, s, len) == 0;
}

/* strtod needs NUL: numbers longer than this are not numbers we accept */
#define NUM_MAX 64

/* tok as a C string in buf: -1 when empty or too long, else 0 with *bad the
 * first byte not in chars (0: none) */
static int
tok_copy(const char *tok, size_t len, const char *chars, char buf[NUM_MAX], char *bad)
{
	if (len == 0 || len >= NUM_MAX)
		return -1;
	memcpy(buf, tok, len);
	buf[len] = '\0';
	*bad = 0;
	for (size_t i = 0; i < len && !*bad; i++)
		if (!strchr(chars, buf[i]))
			*bad = buf[i];
	return 0;
}

int
text_tok_float(const char *tok, size_t len, double *out)
{
	char buf[NUM_MAX], bad;
	/* decimal only: strtod would also take hex floats, "nan(...)", "infinity" */
	if (tok_copy(tok, len, "0123456789+-.eE", buf, &bad) != 0)
		return -1;
	if (bad)
		return bad == 'n' || bad == 'N' || bad == 'i' || bad == 'I' ? 1 : -1;
	char *e;
	errno = 0;
	double v = strtod(buf, &e);
	if (e != buf + len)
		return -1;
	if (!isfinite(v) || fabs(v) > 3.4028234663852886e38)
		return 1;
	*out = v;
	return 0;
}

int
text_tok_int(const char *tok, size_t len, int64_t *out)
{
	char buf[NUM_MAX], bad;
	if (tok_copy(tok, len, "0123456789+-", buf, &bad) != 0 || bad)
		return -1;
	char *e;
	errno = 0;
	long long v = strtoll(buf, &e, 10);
	if (e != buf + len || errno != 0)
		return -1;
	*out = v;
	return 0;
}

/* tokens in messages: bounded, so a megabyte of garbage stays one line */
#define TOK_SHOW 40

int
text_float(struct text_reader *t, const char *what, float *out)
{
	const char *tok;
	size_t len;
	if (!text_token(t, &tok, &len))
		return err_input(t->name, t->line, "missing %s", what);
	double v;
	int r = text_tok_float(tok, len, &v);
	int show = (int)(len < TOK_SHOW ? len : TOK_SHOW);
	if (r > 0)
		return err_input(t->name, t->line, "%s is not a finite number: '%.*s'", what, show, tok);
	if (r < 0)
		return err_input(t->name, t->line, "bad number for %s: '%.*s'", what, show, tok);
	*out = (float)v;
	return 0;
}

int
text_uint(struct text_reader *t, const char *what, uint64_t max, uint64_t *out)
{
	const char *tok;
	size_t len;
	if (!text_token(t, &tok, &len))
		return err_input(t->name, t->line, "missing %s", what);
	int64_t v;
	int show = (int)(len < TOK_SHOW ? len : TOK_SHOW);
	if (text_tok_int(tok, len, &v) != 0)
		return err_input(t->name, t->line, "bad integer for %s: '%.*s'", what, show, tok);
	if (v < 0 || (uint64_t)v > max)
		return err_input(t->name, t->line, "%s out of range: %lld (0..%llu)", what, (long long)v,
				 (unsigned long long)max);
	*out = (uint64_t)v;
	return 0;
}
