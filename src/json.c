/* json.c: JSON out (escaped, one layout) and in (strict) (see json.h). */
#include "json.h"

#include "err.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

// >>writer
void
json_init(struct json_writer *w, FILE *f)
{
	memset(w, 0, sizeof(*w));
	w->f = f;
}

/* two spaces per enclosing one-element-per-line container below level depth */
static void
indent(struct json_writer *w, uint32_t depth)
{
	for (uint32_t i = 0; i < depth; i++)
		if (w->lines[i])
			fputs("  ", w->f);
}

/* separator and indentation before a value or key at the current level */
static void
before_value(struct json_writer *w)
{
	if (w->key_pending) {
		w->key_pending = false;
		return;
	}
	if (w->depth == 0)
		return;
	uint32_t d = w->depth - 1;
	if (w->count[d])
		fputc(',', w->f);
	if (w->lines[d]) {
		fputc('\n', w->f);
		indent(w, w->depth);
	} else if (w->count[d]) {
		fputc(' ', w->f);
	}
	if (w->count[d] < UINT8_MAX)
		w->count[d]++;
}

static void
open_container(struct json_writer *w, char c, int flags)
{
	if (w->depth >= JSON_MAX_DEPTH)
		return;
	before_value(w);
	fputc(c, w->f);
	w->count[w->depth] = 0;
	w->lines[w->depth] = (flags & JSON_LINES) != 0;
	w->close[w->depth] = c == '{' ? '}' : ']';
	w->depth++;
}

void
json_object(struct json_writer *w, int flags)
{
	open_container(w, '{', flags);
}

void
json_array(struct json_writer *w, int flags)
{
	open_container(w, '[', flags);
}

void
json_end(struct json_writer *w)
{
	if (w->depth == 0)
		return;
	w->depth--;
	if (w->lines[w->depth] && w->count[w->depth]) {
		fputc('\n', w->f);
		indent(w, w->depth);
	}
	fputc(w->close[w->depth], w->f);
}

void
json_key(struct json_writer *w, const char *key)
{
	before_value(w);
	json_write_string(w->f, key);
	fputs(": ", w->f);
	w->key_pending = true;
}

/* length of the valid UTF-8 sequence at s (RFC 3629: no overlongs, no
 * surrogates, at most U+10FFFF), 0 if it is not one */
static size_t
utf8_len(const unsigned char *s)
{
	if (s[0] < 0x80)
		return 1;
	size_t n = s[0] >= 0xc2 && s[0] <= 0xdf ? 2 : s[0] >= 0xe0 && s[0] <= 0xef ? 3 : s[0] >= 0xf0 && s[0] <= 0xf4 ? 4 : 0;
	for (size_t i = 1; i < n; i++)
		if ((s[i] & 0xc0) != 0x80)
			return 0;
	if ((n == 3 && s[0] == 0xe0 && s[1] < 0xa0) || (n == 3 && s[0] == 0xed && s[1] >= 0xa0) ||
	    (n == 4 && s[0] == 0xf0 && s[1] < 0x90) || (n == 4 && s[0] == 0xf4 && s[1] >= 0x90))
		return 0;
	return n;
}

void
json_write_string(FILE *f, const char *str)
{
	const unsigned char *s = (const unsigned char *)str;
	fputc('"', f);
	while (*s) {
		unsigned char c = *s;
		size_t n = utf8_len(s);
		if (c == '"' || c == '\\') {
			fputc('\\', f);
			fputc(c, f);
		} else if (c == '\n') {
			fputs("\\n", f);
		} else if (c == '\t') {
			fputs("\\t", f);
		} else if (c == '\r') {
			fputs("\\r", f);
		} else if (c < 0x20 || c == 0x7f) {
			fprintf(f, "\\u%04x", c);
		} else if (n == 0) {
			fputs("\\ufffd", f); /* not UTF-8: the replacement character */
			n = 1;
		} else {
			fwrite(s, 1, n, f);
		}
		s += n ? n : 1;
	}
	fputc('"', f);
}

void
json_string(struct json_writer *w, const char *s)
{
	before_value(w);
	json_write_string(w->f, s ? s : "");
}

void
json_uint(struct json_writer *w, uint64_t v)
{
	before_value(w);
	fprintf(w->f, "%" PRIu64, v);
}

void
json_int(struct json_writer *w, int64_t v)
{
	before_value(w);
	fprintf(w->f, "%" PRId64, v);
}

void
json_double(struct json_writer *w, double v, const char *fmt)
{
	before_value(w);
	if (!isfinite(v)) {
		fputs("null", w->f);
		return;
	}
	char buf[64];
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
	snprintf(buf, sizeof(buf), fmt, v);
#pragma GCC diagnostic pop
	fputs(buf, w->f);
}

void
json_bool(struct json_writer *w, bool v)
{
	before_value(w);
	fputs(v ? "true" : "false", w->f);
}

void
json_null(struct json_writer *w)
{
	before_value(w);
	fputs("null", w->f);
}

void
json_kv_string(struct json_writer *w, const char *key, const char *s)
{
	json_key(w, key);
	json_string(w, s);
}

void
json_kv_uint(struct json_writer *w, const char *key, uint64_t v)
{
	json_key(w, key);
	json_uint(w, v);
}

void
json_kv_double(struct json_writer *w, const char *key, double v, const char *fmt)
{
	json_key(w, key);
	json_double(w, v, fmt);
}

void
json_kv_doubles(struct json_writer *w, const char *key, const double *v, size_t n, const char *fmt)
{
	json_key(w, key);
	json_array(w, 0);
	for (size_t i = 0; i < n; i++)
		json_double(w, v[i], fmt);
	json_end(w);
}

void
json_kv_bool(struct json_writer *w, const char *key, bool v)
{
	json_key(w, key);
	json_bool(w, v);
}

void
json_finish(struct json_writer *w)
{
	while (w->depth)
		json_end(w);
	fputc('\n', w->f);
}

// >>reader
struct parser {
	arena *a;
	const char *name;
	const unsigned char *p, *end;
	int line;
	int status;
};

static int
perr(struct parser *ps, const char *what)
{
	if (ps->status == 0)
		ps->status = err_input(ps->name, ps->line, "%s", what);
	return ps->status;
}

static void
skip_ws(struct parser *ps)
{
	while (ps->p < ps->end && (*ps->p == ' ' || *ps->p == '\t' || *ps->p == '\n' || *ps->p == '\r')) {
		if (*ps->p == '\n')
			ps->line++;
		ps->p++;
	}
}

static bool
literal(struct parser *ps, const char *word)
{
	size_t n = strlen(word);
	if ((size_t)(ps->end - ps->p) < n || memcmp(ps->p, word, n) != 0)
		return false;
	ps->p += n;
	return true;
}

static int
hex4(struct parser *ps, uint32_t *v)
{
	*v = 0;
	for (int i = 0; i < 4; i++, ps->p++) {
		if (ps->p >= ps->end)
			return perr(ps, "unterminated \\u escape");
		unsigned c = *ps->p;
		uint32_t d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : 16;
		if (d == 16)
			return perr(ps, "\\u needs four hex digits");
		*v = *v << 4 | d;
	}
	return 0;
}

static size_t
put_utf8(unsigned char *o, uint32_t cp)
{
	if (cp < 0x80) {
		o[0] = (unsigned char)cp;
		return 1;
	}
	if (cp < 0x800) {
		o[0] = (unsigned char)(0xc0 | cp >> 6);
		o[1] = (unsigned char)(0x80 | (cp & 0x3f));
		return 2;
	}
	if (cp < 0x10000) {
		o[0] = (unsigned char)(0xe0 | cp >> 12);
		o[1] = (unsigned char)(0x80 | (cp >> 6 & 0x3f));
		o[2] = (unsigned char)(0x80 | (cp & 0x3f));
		return 3;
	}
	o[0] = (unsigned char)(0xf0 | cp >> 18);
	o[1] = (unsigned char)(0x80 | (cp >> 12 & 0x3f));
	o[2] = (unsigned char)(0x80 | (cp >> 6 & 0x3f));
	o[3] = (unsigned char)(0x80 | (cp & 0x3f));
	return 4;
}

/* at the opening quote; the decoded string is never longer than its source */
static int
parse_string(struct parser *ps, const char **out, size_t *out_len)
{
	ps->p++;
	const unsigned char *start = ps->p;
	size_t cap = 0;
	while (start + cap < ps->end && start[cap] != '"')
		cap += start[cap] == '\\' && start + cap + 1 < ps->end ? 2 : 1;
	unsigned char *o = arena_try_push(ps->a, 1, cap + 1, 1);
	if (!o)
		return perr(ps, "string too long for the arena");
	size_t n = 0;
	for (;;) {
		if (ps->p >= ps->end)
			return perr(ps, "unterminated string");
		unsigned char c = *ps->p;
		if (c == '"') {
			ps->p++;
			break;
		}
		if (c < 0x20)
			return perr(ps, c == 0 ? "a NUL byte in a string" : "a control byte in a string (escape it)");
		if (c != '\\') {
			size_t k = utf8_len(ps->p);
			if (k == 0 || ps->p + k > ps->end)
				return perr(ps, "a string that is not UTF-8");
			memcpy(o + n, ps->p, k);
			n += k;
			ps->p += k;
			continue;
		}
		if (++ps->p >= ps->end)
			return perr(ps, "unterminated string");
		c = *ps->p++;
		static const char simple_in[] = "\"\\/bfnrt", simple_out[] = "\"\\/\b\f\n\r\t";
		const char *at = c ? strchr(simple_in, c) : NULL;
		if (at) {
			o[n++] = (unsigned char)simple_out[at - simple_in];
			continue;
		}
		if (c != 'u')
			return perr(ps, "unknown escape in a string");
		uint32_t cp;
		TRY(hex4(ps, &cp));
		if (cp >= 0xdc00 && cp <= 0xdfff)
			return perr(ps, "a lone low surrogate in a \\u escape");
		if (cp >= 0xd800 && cp <= 0xdbff) {
			uint32_t lo;
			if (!literal(ps, "\\u"))
				return perr(ps, "a high surrogate without its low half");
			TRY(hex4(ps, &lo));
			if (lo < 0xdc00 || lo > 0xdfff)
				return perr(ps, "a high surrogate without its low half");
			cp = 0x10000 + ((cp - 0xd800) << 10) + (lo - 0xdc00);
		}
		n += put_utf8(o + n, cp);
	}
	o[n] = '\0';
	*out = (const char *)o;
	*out_len = n;
	return 0;
}

/* RFC 8259's grammar exactly, then strtod (the C locale's) for the value */
static int
parse_number(struct parser *ps, double *v)
{
	const unsigned char *s = ps->p;
	const unsigned char *q = s;
	if (q < ps->end && *q == '-')
		q++;
	if (q < ps->end && *q == '0') {
		q++;
	} else if (q < ps->end && *q >= '1' && *q <= '9') {
		while (q < ps->end && *q >= '0' && *q <= '9')
			q++;
	} else {
		return perr(ps, "not a JSON value");
	}
	if (q < ps->end && *q == '.') {
		q++;
		if (q >= ps->end || *q < '0' || *q > '9')
			return perr(ps, "a digit must follow the decimal point");
		while (q < ps->end && *q >= '0' && *q <= '9')
			q++;
	}
	if (q < ps->end && (*q == 'e' || *q == 'E')) {
		q++;
		if (q < ps->end && (*q == '+' || *q == '-'))
			q++;
		if (q >= ps->end || *q < '0' || *q > '9')
			return perr(ps, "a digit must follow the exponent");
		while (q < ps->end && *q >= '0' && *q <= '9')
			q++;
	}
	if (q < ps->end && *q >= '0' && *q <= '9')
		return perr(ps, "a number with a leading zero");
	char buf[64];
	size_t n = (size_t)(q - s);
	if (n >= sizeof(buf))
		return perr(ps, "a number longer than 63 characters");
	memcpy(buf, s, n);
	buf[n] = '\0';
	errno = 0;
	*v = strtod(buf, NULL);
	if (!isfinite(*v))
		return perr(ps, "a number out of range");
	ps->p = q;
	return 0;
}

static int parse_value(struct parser *ps, struct json_value *v, int depth);

static int
parse_container(struct parser *ps, struct json_value *v, int depth)
{
	bool object = *ps->p == '{';
	unsigned char close = object ? '}' : ']';
	v->type = object ? JSON_OBJECT : JSON_ARRAY;
	ps->p++;
	skip_ws(ps);
	if (ps->p < ps->end && *ps->p == close) {
		ps->p++;
		return 0;
	}
	struct json_value **tail = &v->child;
	for (;;) {
		skip_ws(ps);
		struct json_value *e = arena_try_push(ps->a, sizeof(*e), 1, _Alignof(struct json_value));
		if (!e)
			return perr(ps, "too many values for the arena");
		if (object) {
			if (ps->p >= ps->end || *ps->p != '"')
				return perr(ps, "an object key must be a string");
			size_t len = 0;
			int kline = ps->line;
			TRY(parse_string(ps, &e->key, &len));
			if (strlen(e->key) != len)
				return perr(ps, "a NUL byte in an object key");
			for (const struct json_value *o = v->child; o; o = o->next)
				if (strcmp(o->key, e->key) == 0) {
					ps->line = kline;
					return perr(ps, "a duplicate key in an object");
				}
			skip_ws(ps);
			if (ps->p >= ps->end || *ps->p != ':')
				return perr(ps, "':' must follow an object key");
			ps->p++;
			skip_ws(ps);
		}
		TRY(parse_value(ps, e, depth + 1));
		*tail = e;
		tail = &e->next;
		v->count++;
		skip_ws(ps);
		if (ps->p < ps->end && *ps->p == ',') {
			ps->p++;
			skip_ws(ps);
			if (ps->p < ps->end && *ps->p == close)
				return perr(ps, "a trailing comma");
			continue;
		}
		if (ps->p < ps->end && *ps->p == close) {
			ps->p++;
			return 0;
		}
		return perr(ps, object ? "',' or '}' expected in an object" : "',' or ']' expected in an array");
	}
}

static int
parse_value(struct parser *ps, struct json_value *v, int depth)
{
	skip_ws(ps);
	v->line = ps->line;
	if (ps->p >= ps->end)
		return perr(ps, "a value expected, the end found");
	if (depth > JSON_MAX_DEPTH)
		return perr(ps, "nested deeper than 32 levels");
	switch (*ps->p) {
	case '{':
	case '[': return parse_container(ps, v, depth);
	case '"': v->type = JSON_STRING; return parse_string(ps, &v->str, &v->len);
	case 't':
	case 'f':
	case 'n':
		if (literal(ps, "true") || literal(ps, "false")) {
			v->type = JSON_BOOL;
			v->b = ps->p[-2] == 'u'; /* "true" ends in "ue", "false" in "se" */
			return 0;
		}
		if (literal(ps, "null")) {
			v->type = JSON_NULL;
			return 0;
		}
		return perr(ps, "not a JSON value");
	default: v->type = JSON_NUMBER; return parse_number(ps, &v->num);
	}
}

int
json_parse(arena *a, const char *name, const char *text, size_t len, struct json_value **out)
{
	arena_temp t = arena_temp_begin(a);
	struct parser ps = {a, name, (const unsigned char *)text, (const unsigned char *)text + len, 1, 0};
	struct json_value *root = arena_try_push(a, sizeof(*root), 1, _Alignof(struct json_value));
	if (!root)
		return err_input(name, 0, "no arena memory to read JSON");
	int st = parse_value(&ps, root, 1);
	if (st == 0) {
		skip_ws(&ps);
		if (ps.p != ps.end)
			st = perr(&ps, *ps.p ? "bytes after the JSON value" : "a NUL byte after the JSON value");
	}
	if (st != 0) {
		arena_temp_end(t);
		return st;
	}
	*out = root;
	return 0;
}

const struct json_value *
json_get(const struct json_value *o, const char *key)
{
	if (!o || o->type != JSON_OBJECT)
		return NULL;
	for (const struct json_value *e = o->child; e; e = e->next)
		if (strcmp(e->key, key) == 0)
			return e;
	return NULL;
}

/* o's member key if it is of type t, else NULL: what the typed getters share */
static const struct json_value *
get_typed(const struct json_value *o, const char *key, enum json_type t)
{
	const struct json_value *v = json_get(o, key);
	return v && v->type == t ? v : NULL;
}

bool
json_get_string(const struct json_value *o, const char *key, const char **s)
{
	const struct json_value *v = get_typed(o, key, JSON_STRING);
	if (v)
		*s = v->str;
	return v != NULL;
}

bool
json_get_number(const struct json_value *o, const char *key, double *n)
{
	const struct json_value *v = get_typed(o, key, JSON_NUMBER);
	if (v)
		*n = v->num;
	return v != NULL;
}

bool
json_get_bool(const struct json_value *o, const char *key, bool *b)
{
	const struct json_value *v = get_typed(o, key, JSON_BOOL);
	if (v)
		*b = v->b;
	return v != NULL;
}
