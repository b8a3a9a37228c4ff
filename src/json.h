/* json.h: the one JSON writer and the one JSON reader.
 *
 * Writer: every JSON faust prints or writes (bench, selftest, memreport,
 * reference sidecars, accuracy, the --dump index) goes through it, so every
 * string is escaped the same way (RFC 8259: quote, backslash, control
 * bytes as \n or \u00XX; bytes that are not UTF-8 become U+FFFD, so the
 * output is always valid UTF-8) and numbers that are not finite are null.
 * Layout: ", " and ": " separators on one line; a container opened with
 * the _LINES flag puts each element on its own line, indented.
 * Reader: strict RFC 8259 (no comments, trailing commas, leading zeros,
 * lone surrogates, control bytes in strings, invalid UTF-8, duplicate keys
 * or trailing bytes; depth at most JSON_MAX_DEPTH) into a tree in an arena.
 * Errors name the file and line: "FILE:LINE: what is wrong" (exit 3).
 * Does not: stream input, keep key order other than the file's, or allocate
 * outside the arena it is given.
 */
#ifndef FAUST_JSON_H
#define FAUST_JSON_H

#include "arena.h"

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#define JSON_MAX_DEPTH 32

// >>writer
enum { JSON_LINES = 1 }; /* json_object / json_array flag: one element per line */

struct json_writer {
	FILE *f;
	uint32_t depth;
	bool key_pending;                   /* a key was written: its value comes next */
	uint8_t count[JSON_MAX_DEPTH];      /* elements so far at each level (saturates) */
	uint8_t lines[JSON_MAX_DEPTH];      /* JSON_LINES at each level */
	char close[JSON_MAX_DEPTH];         /* '}' or ']' */
};

/* Nesting deeper than JSON_MAX_DEPTH is a programming error: the writer
 * stops descending (the output is then not valid JSON). */
void json_init(struct json_writer *w, FILE *f);
void json_object(struct json_writer *w, int flags);
void json_array(struct json_writer *w, int flags);
/* Closes the innermost object or array. */
void json_end(struct json_writer *w);
/* The key of the next value (inside an object). */
void json_key(struct json_writer *w, const char *key);
void json_string(struct json_writer *w, const char *s);
void json_uint(struct json_writer *w, uint64_t v);
void json_int(struct json_writer *w, int64_t v);
/* fmt: a printf format for one double ("%.4f", "%.6g"); null if not finite. */
void json_double(struct json_writer *w, double v, const char *fmt);
void json_bool(struct json_writer *w, bool v);
void json_null(struct json_writer *w);
/* A key and its value, in one call. */
void json_kv_string(struct json_writer *w, const char *key, const char *s);
void json_kv_uint(struct json_writer *w, const char *key, uint64_t v);
void json_kv_double(struct json_writer *w, const char *key, double v, const char *fmt);
void json_kv_bool(struct json_writer *w, const char *key, bool v);
/* key: [v[0], ..., v[n-1]], each printed with fmt */
void json_kv_doubles(struct json_writer *w, const char *key, const double *v, size_t n, const char *fmt);
/* Finishes the document with a newline. */
void json_finish(struct json_writer *w);
/* Writes s as a JSON string literal, quotes included. */
void json_write_string(FILE *f, const char *s);

// >>reader
enum json_type { JSON_NULL, JSON_BOOL, JSON_NUMBER, JSON_STRING, JSON_ARRAY, JSON_OBJECT };

struct json_value {
	enum json_type type;
	const char *key;           /* member of an object: its key */
	struct json_value *child;  /* array or object: first element */
	struct json_value *next;   /* next element of the parent */
	uint32_t count;            /* array or object: elements */
	int line;                  /* where it starts, for messages */
	bool b;
	double num;
	const char *str;           /* JSON_STRING: UTF-8, NUL-terminated */
	size_t len;                /* its length (it may contain \u0000) */
};

/* Parses text (len bytes) named name (for messages) into a tree in a.
 * Returns 0, or FAUST_EXIT_INPUT after "name:line: what is wrong"; on
 * failure nothing stays pushed in a. */
int json_parse(arena *a, const char *name, const char *text, size_t len, struct json_value **out);
/* The member key of object o, or NULL (also when o is not an object). */
const struct json_value *json_get(const struct json_value *o, const char *key);
/* The member's string, number or bool, if it is there with that type. */
bool json_get_string(const struct json_value *o, const char *key, const char **s);
bool json_get_number(const struct json_value *o, const char *key, double *v);
bool json_get_bool(const struct json_value *o, const char *key, bool *v);

#endif
