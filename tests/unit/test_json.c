/* test_json: the one JSON writer (escaping, layout, non-finite numbers) and
 * the strict reader (what it accepts, what it refuses and the line it
 * names), and that what the writer writes the reader reads back. */
#include "err.h"
#include "json.h"
#include "support.h"

#include <stdlib.h>
#include <string.h>

static char buf[4096];

/* runs fn's writes into buf */
static const char *
written(void (*fn)(struct json_writer *w))
{
	FILE *f = fmemopen(buf, sizeof(buf), "w");
	struct json_writer w;
	json_init(&w, f);
	fn(&w);
	fclose(f);
	return buf;
}

static void
write_escapes(struct json_writer *w)
{
	json_object(w, 0);
	json_key(w, "s");
	json_string(w, "q\" b\\ n\n t\t c\x01 d\x7f u\xc3\xa9 bad\xff\xc3 end");
	json_key(w, "k\"ey");
	json_uint(w, 18446744073709551615u);
	json_finish(w);
}

TEST(writer_escapes)
{
	const char *s = written(write_escapes);
	const char *want = "{\"s\": \"q\\\" b\\\\ n\\n t\\t c\\u0001 d\\u007f u\xc3\xa9 bad\\ufffd\\ufffd end\", "
			   "\"k\\\"ey\": 18446744073709551615}\n";
	CHECK(strcmp(s, want) == 0, "got '%s'\nwant '%s'", s, want);
}

static void
write_layout(struct json_writer *w)
{
	json_object(w, 0);
	json_key(w, "a");
	json_array(w, JSON_LINES);
	for (int i = 0; i < 2; i++) {
		json_object(w, 0);
		json_key(w, "x");
		json_double(w, i ? 1.0 / 0.0 : 0.25, "%.3f");
		json_key(w, "ok");
		json_bool(w, i);
		json_key(w, "n");
		json_null(w);
		json_end(w);
	}
	json_end(w);
	json_key(w, "e");
	json_array(w, JSON_LINES);
	json_end(w);
	json_key(w, "i");
	json_int(w, -3);
	json_finish(w);
}

TEST(writer_layout_and_nonfinite)
{
	const char *s = written(write_layout);
	const char *want = "{\"a\": [\n  {\"x\": 0.250, \"ok\": false, \"n\": null},\n  {\"x\": null, \"ok\": true, "
			   "\"n\": null}\n], \"e\": [], \"i\": -3}\n";
	CHECK(strcmp(s, want) == 0, "got '%s'\nwant '%s'", s, want);
}

TEST(round_trip)
{
	arena *a = test_arena(1 << 16);
	const char *s = written(write_escapes);
	struct json_value *v;
	int st = json_parse(a, "mem", s, strlen(s), &v);
	CHECK(st == 0, "parse: %d", st);
	const char *str = NULL;
	CHECK(json_get_string(v, "s", &str) && strcmp(str, "q\" b\\ n\n t\t c\x01 d\x7f u\xc3\xa9 bad\xef\xbf\xbd\xef\xbf\xbd end") == 0,
	      "s = '%s'", str ? str : "(none)");
	double n = 0;
	CHECK(json_get_number(v, "k\"ey", &n) && n == 18446744073709551615.0, "k\"ey = %g", n);
	s = written(write_layout);
	CHECK(json_parse(a, "mem", s, strlen(s), &v) == 0, "layout parse");
	const struct json_value *arr = json_get(v, "a");
	CHECK(arr && arr->type == JSON_ARRAY && arr->count == 2, "a: 2 elements");
	bool b = false;
	CHECK(arr && json_get_bool(arr->child->next, "ok", &b) && b, "a[1].ok true");
	CHECK(arr && json_get(arr->child->next, "x")->type == JSON_NULL, "a[1].x null");
	CHECK(json_get(v, "e")->count == 0 && json_get_number(v, "i", &n) && n == -3, "e empty, i -3");
}

TEST(reader_accepts)
{
	arena *a = test_arena(1 << 16);
	static const char *const ok[] = {
		"0", "-0", "1e3", "-1.5E-7", "0.5", "\"\"", "[]", "{}", " [1, [2, [3]], {\"a\": {}}] ",
		"\"\\u00e9\\ud83d\\ude00\\/\\b\\f\\r\"", "true", "false", "null", "\"\xf0\x9f\x98\x80\"",
	};
	for (size_t i = 0; i < sizeof(ok) / sizeof(ok[0]); i++) {
		struct json_value *v;
		CHECK(json_parse(a, "ok", ok[i], strlen(ok[i]), &v) == 0, "refused '%s'", ok[i]);
	}
	struct json_value *v;
	const char *s = "\"\\u00e9\\ud83d\\ude00\"";
	CHECK(json_parse(a, "u", s, strlen(s), &v) == 0 && strcmp(v->str, "\xc3\xa9\xf0\x9f\x98\x80") == 0,
	      "surrogate pair decoded");
	CHECK(json_parse(a, "nul", "\"a\\u0000b\"", 10, &v) == 0 && v->len == 3 && v->str[1] == '\0',
	      "\\u0000 keeps its length");
}

TEST(reader_refuses)
{
	arena *a = test_arena(1 << 16);
	static const struct {
		const char *text;
		const char *message;
	} bad[] = {
		{"", "bad.json:1: a value expected, the end found"},
		{"[1,]", "bad.json:1: a trailing comma"},
		{"{\"a\": 1,\n}", "bad.json:2: a trailing comma"},
		{"01", "bad.json:1: a number with a leading zero"},
		{"1.", "bad.json:1: a digit must follow the decimal point"},
		{"1e", "bad.json:1: a digit must follow the exponent"},
		{"+1", "bad.json:1: not a JSON value"},
		{"NaN", "bad.json:1: not a JSON value"},
		{"1e999", "bad.json:1: a number out of range"},
		{"\"abc", "bad.json:1: unterminated string"},
		{"\"a\nb\"", "bad.json:1: a control byte in a string (escape it)"},
		{"\"\\x\"", "bad.json:1: unknown escape in a string"},
		{"\"\\u12\"", "bad.json:1: \\u needs four hex digits"},
		{"\"\\udc00\"", "bad.json:1: a lone low surrogate in a \\u escape"},
		{"\"\\ud800x\"", "bad.json:1: a high surrogate without its low half"},
		{"\"\xff\"", "bad.json:1: a string that is not UTF-8"},
		{"\"\xc0\xaf\"", "bad.json:1: a string that is not UTF-8"},
		{"\"\xed\xa0\x80\"", "bad.json:1: a string that is not UTF-8"},
		{"{\"a\": 1, \"a\": 2}", "bad.json:1: a duplicate key in an object"},
		{"{1: 2}", "bad.json:1: an object key must be a string"},
		{"{\"a\" 1}", "bad.json:1: ':' must follow an object key"},
		{"[1 2]", "bad.json:1: ',' or ']' expected in an array"},
		{"{}\n{}", "bad.json:2: bytes after the JSON value"},
		{"// c\n1", "bad.json:1: not a JSON value"},
		{"tru", "bad.json:1: not a JSON value"},
		{"[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]", "bad.json:1: nested deeper than 32 levels"},
	};
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		size_t pos = a->pos;
		struct json_value *v;
		test_capture_begin();
		int st = json_parse(a, "bad.json", bad[i].text, strlen(bad[i].text), &v);
		const char *msg = test_capture_end();
		CHECK(st == FAUST_EXIT_INPUT && strcmp(msg, bad[i].message) == 0, "'%s': %d '%s', want '%s'",
		      bad[i].text, st, msg, bad[i].message);
		CHECK(a->pos == pos, "'%s': %zu bytes left pushed", bad[i].text, a->pos - pos);
	}
	/* a NUL byte in the text */
	struct json_value *v;
	test_capture_begin();
	int st = json_parse(a, "bad.json", "{}\0", 3, &v);
	const char *msg = test_capture_end();
	CHECK(st == FAUST_EXIT_INPUT && strcmp(msg, "bad.json:1: a NUL byte after the JSON value") == 0, "NUL: '%s'",
	      msg);
}

int
main(void)
{
	RUN(writer_escapes);
	RUN(writer_layout_and_nonfinite);
	RUN(round_trip);
	RUN(reader_accepts);
	RUN(reader_refuses);
	return test_summary("test_json");
}
