/* mesh_ply.c: PLY, ascii and binary_little_endian (see mesh_load.h).
 *
 * vertex: x y z and optionally nx ny nz, float or double (any scalar type
 * is read); face: a list named vertex_indices (or vertex_index) of an
 * integer type, polygons fanned. Every other property and element is
 * skipped by its type. Binary errors name the byte offset.
 */
#include "mesh_load.h"

#include "err.h"
#include "text.h"

#include <math.h>
#include <string.h>

enum ply_type { T_NONE, T_I8, T_U8, T_I16, T_U16, T_I32, T_U32, T_F32, T_F64 };

static const struct {
	const char *name;
	enum ply_type type;
} type_names[] = {
	{"char", T_I8},     {"int8", T_I8},     {"uchar", T_U8},    {"uint8", T_U8},
	{"short", T_I16},   {"int16", T_I16},   {"ushort", T_U16},  {"uint16", T_U16},
	{"int", T_I32},     {"int32", T_I32},   {"uint", T_U32},    {"uint32", T_U32},
	{"float", T_F32},   {"float32", T_F32}, {"double", T_F64},  {"float64", T_F64},
};

static const uint32_t type_size[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};

#define PLY_MAX_ELEMENTS 16
#define PLY_MAX_PROPS 32

struct ply_prop {
	enum ply_type type;       /* scalar, or the item type of a list */
	enum ply_type count_type; /* T_NONE: not a list */
	char name[32];
};

struct ply_element {
	char name[32];
	uint64_t count;
	uint32_t prop_count;
	struct ply_prop props[PLY_MAX_PROPS];
};

struct ply {
	const char *name;
	bool binary;
	uint32_t element_count;
	struct ply_element elements[PLY_MAX_ELEMENTS];
};

static enum ply_type
parse_type(const char *tok, size_t len)
{
	for (size_t i = 0; i < ARRAY_SIZE(type_names); i++)
		if (text_tok_is(tok, len, type_names[i].name))
			return type_names[i].type;
	return T_NONE;
}

static void
copy_name(char dst[32], const char *tok, size_t len)
{
	size_t n = len < 31 ? len : 31;
	memcpy(dst, tok, n);
	dst[n] = '\0';
}

static int
parse_header(struct ply *p, struct text_reader *t)
{
	const char *tok;
	size_t len;
	if (!text_token(t, &tok, &len) || !text_tok_is(tok, len, "ply"))
		return err_input(p->name, t->line, "not a PLY file (first line must be 'ply')");
	bool have_format = false;
	for (;;) {
		if (!text_next_line(t))
			return err_input(p->name, t->line, "header has no end_header");
		if (!text_token(t, &tok, &len))
			continue;
		if (text_tok_is(tok, len, "comment") || text_tok_is(tok, len, "obj_info"))
			continue;
		if (text_tok_is(tok, len, "end_header"))
			break;
		if (text_tok_is(tok, len, "format")) {
			text_token(t, &tok, &len);
			if (text_tok_is(tok, len, "ascii"))
				p->binary = false;
			else if (text_tok_is(tok, len, "binary_little_endian"))
				p->binary = true;
			else
				return err_input(p->name, t->line, "unsupported PLY format '%.*s'",
						 (int)(len < 40 ? len : 40), tok);
			have_format = true;
		} else if (text_tok_is(tok, len, "element")) {
			if (p->element_count == PLY_MAX_ELEMENTS)
				return err_input(p->name, t->line, "more than %d elements", PLY_MAX_ELEMENTS);
			struct ply_element *e = &p->elements[p->element_count++];
			if (!text_token(t, &tok, &len))
				return err_input(p->name, t->line, "element without a name");
			copy_name(e->name, tok, len);
			TRY(text_uint(t, "element count", UINT32_MAX, &e->count));
		} else if (text_tok_is(tok, len, "property")) {
			if (p->element_count == 0)
				return err_input(p->name, t->line, "property before any element");
			struct ply_element *e = &p->elements[p->element_count - 1];
			if (e->prop_count == PLY_MAX_PROPS)
				return err_input(p->name, t->line, "more than %d properties", PLY_MAX_PROPS);
			struct ply_prop *pr = &e->props[e->prop_count++];
			text_token(t, &tok, &len);
			if (text_tok_is(tok, len, "list")) {
				text_token(t, &tok, &len);
				pr->count_type = parse_type(tok, len);
				if (pr->count_type == T_NONE || pr->count_type >= T_F32)
					return err_input(p->name, t->line, "bad list count type '%.*s'",
							 (int)(len < 40 ? len : 40), tok);
				text_token(t, &tok, &len);
			}
			pr->type = parse_type(tok, len);
			if (pr->type == T_NONE)
				return err_input(p->name, t->line, "unknown property type '%.*s'",
						 (int)(len < 40 ? len : 40), tok);
			if (!text_token(t, &tok, &len))
				return err_input(p->name, t->line, "property without a name");
			copy_name(pr->name, tok, len);
		} else {
			return err_input(p->name, t->line, "unknown PLY header keyword '%.*s'",
					 (int)(len < 40 ? len : 40), tok);
		}
	}
	if (!have_format)
		return err_input(p->name, t->line, "header has no format line");
	return 0;
}

static double
read_scalar(const uint8_t *b, enum ply_type ty)
{
	/* little-endian by bytes: correct on any host */
	uint64_t u = 0;
	for (uint32_t i = 0; i < type_size[ty]; i++)
		u |= (uint64_t)b[i] << (8 * i);
	switch (ty) {
	case T_I8: return (double)(int8_t)(uint8_t)u;
	case T_U8: return (double)(uint8_t)u;
	case T_I16: return (double)(int16_t)(uint16_t)u;
	case T_U16: return (double)(uint16_t)u;
	case T_I32: return (double)(int32_t)(uint32_t)u;
	case T_U32: return (double)(uint32_t)u;
	case T_F32: {
		union { uint32_t w; float f; } x = {.w = (uint32_t)u}; /* C11 punning */
		return (double)x.f;
	}
	case T_F64: {
		union { uint64_t w; double d; } x = {.w = u};
		return x.d;
	}
	default: return 0;
	}
}

/* A value reader over either encoding. */
struct ply_in {
	struct ply *p;
	struct text_reader t; /* ascii */
	const uint8_t *base, *at, *end; /* binary */
};

/* Reads one value of type ty; 0 or an exit code after a message. */
static int
in_value(struct ply_in *in, enum ply_type ty, const char *what, double *out)
{
	if (in->p->binary) {
		if ((size_t)(in->end - in->at) < type_size[ty])
			return err_input(in->p->name, 0, "byte offset %zu: file truncated in %s",
					 (size_t)(in->at - in->base), what);
		*out = read_scalar(in->at, ty);
		in->at += type_size[ty];
		return 0;
	}
	const char *tok;
	size_t len;
	if (!text_token(&in->t, &tok, &len))
		return err_input(in->p->name, in->t.line, "missing %s", what);
	int r = text_tok_float(tok, len, out);
	if (r > 0)
		return err_input(in->p->name, in->t.line, "%s is not a finite number: '%.*s'", what,
				 (int)(len < 40 ? len : 40), tok);
	if (r < 0)
		return err_input(in->p->name, in->t.line, "bad number for %s: '%.*s'", what,
				 (int)(len < 40 ? len : 40), tok);
	if (ty < T_F32 && *out != floor(*out))
		return err_input(in->p->name, in->t.line, "%s must be an integer: '%.*s'", what,
				 (int)(len < 40 ? len : 40), tok);
	/* what the binary form could hold: keeps list counts and indices in range */
	static const double lo[] = {0, -128, 0, -32768, 0, -2147483648.0, 0, -INFINITY, -INFINITY};
	static const double hi[] = {0, 127, 255, 32767, 65535, 2147483647.0, 4294967295.0, INFINITY,
				    INFINITY};
	if (*out < lo[ty] || *out > hi[ty])
		return err_input(in->p->name, in->t.line, "%s out of range for its type: '%.*s'", what,
				 (int)(len < 40 ? len : 40), tok);
	return 0;
}

/* Start of the next element instance (ascii: its own line). */
static int
in_begin(struct ply_in *in, const char *what, uint64_t i)
{
	if (in->p->binary)
		return 0;
	for (;;) {
		if (!text_next_line(&in->t))
			return err_input(in->p->name, in->t.line, "file ends at %s %llu", what,
					 (unsigned long long)i);
		if (text_more(&in->t))
			return 0;
	}
}

static int
where(struct ply_in *in)
{
	return in->p->binary ? 0 : in->t.line;
}

/* "file: byte offset N: " or "file:line: " before what */
#define PLY_ERR(in, ...)                                                      \
	((in)->p->binary ? err_input((in)->p->name, 0, "byte offset %zu: %s",  \
				     (size_t)((in)->at - (in)->base), __VA_ARGS__) \
			 : err_input((in)->p->name, where(in), "%s", __VA_ARGS__))

static int
find_prop(const struct ply_element *e, const char *name)
{
	for (uint32_t i = 0; i < e->prop_count; i++)
		if (strcmp(e->props[i].name, name) == 0)
			return (int)i;
	return -1;
}

/* Fewest bytes one instance of e can take. */
static uint64_t
min_bytes(const struct ply *p, const struct ply_element *e)
{
	uint64_t n = 0;
	for (uint32_t i = 0; i < e->prop_count; i++) {
		const struct ply_prop *pr = &e->props[i];
		if (!p->binary)
			n += 2; /* a digit and a separator */
		else
			n += type_size[pr->count_type != T_NONE ? pr->count_type : pr->type];
	}
	return n ? n : 1;
}

static int
skip_value(struct ply_in *in, const struct ply_prop *pr)
{
	double v = 0;
	if (pr->count_type == T_NONE)
		return in_value(in, pr->type, pr->name, &v);
	double n = 0;
	TRY(in_value(in, pr->count_type, "list count", &n));
	if (n < 0)
		return PLY_ERR(in, "negative list count");
	if (in->p->binary) {
		uint64_t bytes = (uint64_t)n * type_size[pr->type];
		if (bytes > (uint64_t)(in->end - in->at))
			return PLY_ERR(in, "file truncated in a list");
		in->at += bytes;
		return 0;
	}
	for (uint64_t k = 0; k < (uint64_t)n; k++)
		TRY(in_value(in, pr->type, pr->name, &v));
	return 0;
}

/* Where the parser finds what it keeps: the vertex and face elements, the
 * property index of x y z (and nx ny nz) and of the face's index list. */
struct ply_layout {
	const struct ply_element *ve, *fe;
	int xyz[6]; /* x y z nx ny nz, -1 when absent */
	bool normals;
	int indices;
};

/* Checks the element counts against the bytes left; finds the vertex and face elements. */
static int
find_elements(const struct ply *p, const struct ply_in *in, struct ply_layout *l)
{
	uint64_t left = (uint64_t)(in->end - in->at);
	uint64_t need = 0;
	memset(l, 0, sizeof(*l));
	for (uint32_t i = 0; i < p->element_count; i++) {
		const struct ply_element *e = &p->elements[i];
		uint64_t m = min_bytes(p, e);
		if (e->count > left / m || need + e->count * m > left + 1)
			return err_input(p->name, in->t.line,
					 "header claims %llu %s elements but only %llu bytes follow",
					 (unsigned long long)e->count, e->name, (unsigned long long)left);
		need += e->count * m;
		if (strcmp(e->name, "vertex") == 0)
			l->ve = e;
		else if (strcmp(e->name, "face") == 0)
			l->fe = e;
	}
	return 0;
}

/* The properties the parser keeps, in elements find_elements found. */
static int
find_props(const char *name, int line, struct ply_layout *l)
{
	static const char *const coords[6] = {"x", "y", "z", "nx", "ny", "nz"};
	for (int k = 0; k < 6; k++)
		l->xyz[k] = find_prop(l->ve, coords[k]);
	if (l->xyz[0] < 0 || l->xyz[1] < 0 || l->xyz[2] < 0)
		return err_input(name, line, "vertex element has no x, y and z");
	l->normals = l->xyz[3] >= 0 && l->xyz[4] >= 0 && l->xyz[5] >= 0;
	int pf = find_prop(l->fe, "vertex_indices");
	if (pf < 0)
		pf = find_prop(l->fe, "vertex_index");
	if (pf < 0 || l->fe->props[pf].count_type == T_NONE || l->fe->props[pf].type >= T_F32)
		return err_input(name, line, "face element has no integer list vertex_indices");
	l->indices = pf;
	return 0;
}

/* Vertex i's coordinate or normal component slot (0..5) from property pr. */
static int
read_coord(struct ply_in *in, const struct ply_prop *pr, struct scene_mesh *out, uint64_t i, int slot)
{
	double v = 0;
	TRY(in_value(in, pr->type, pr->name, &v));
	if (!isfinite(v) || fabs(v) > 3.4028234663852886e38)
		return PLY_ERR(in, "vertex coordinate is not finite");
	float *dst = slot < 3 ? out->positions : out->normals;
	dst[i * 3 + (uint64_t)(slot % 3)] = (float)v;
	return 0;
}

/* One face's index list, fanned into triangles. */
static int
read_face(struct ply_in *in, const struct ply_prop *pr, uint64_t vertices, struct mesh_tris *tl)
{
	double n = 0;
	TRY(in_value(in, pr->count_type, "face size", &n));
	if (n < 3)
		return PLY_ERR(in, "face with fewer than 3 vertices");
	uint32_t first = 0, prev = 0;
	for (uint64_t c = 0; c < (uint64_t)n; c++) {
		double x = 0;
		TRY(in_value(in, pr->type, "vertex index", &x));
		if (x < 0 || x >= (double)vertices)
			return PLY_ERR(in, "vertex index out of range");
		uint32_t idx = (uint32_t)x;
		if (c == 0)
			first = idx;
		else if (c >= 2)
			TRY(mesh_tris_add(tl, in->p->name, first, prev, idx));
		prev = idx;
	}
	return 0;
}

/* Instance i of element e: the properties the layout keeps, the rest skipped. */
static int
read_instance(struct ply_in *in, const struct ply_layout *l, const struct ply_element *e, uint64_t i,
	      struct scene_mesh *out, struct mesh_tris *tl)
{
	TRY(in_begin(in, e->name, i));
	for (uint32_t k = 0; k < e->prop_count; k++) {
		const struct ply_prop *pr = &e->props[k];
		int slot = -1;
		for (int s = 0; e == l->ve && s < (l->normals ? 6 : 3); s++)
			if (l->xyz[s] == (int)k)
				slot = s;
		if (slot >= 0 && pr->count_type == T_NONE)
			TRY(read_coord(in, pr, out, i, slot));
		else if (e == l->fe && (int)k == l->indices)
			TRY(read_face(in, pr, l->ve->count, tl));
		else
			TRY(skip_value(in, pr));
	}
	return 0;
}

int
mesh_parse_ply(arena *a, const char *name, const uint8_t *data, size_t size, struct scene_mesh *out)
{
	memset(out, 0, sizeof(*out));
	struct ply_in in;
	memset(&in, 0, sizeof(in));
	struct ply p;
	memset(&p, 0, sizeof(p));
	p.name = name;
	in.p = &p;
	text_init(&in.t, name, data, size, 0);
	TRY(parse_header(&p, &in.t));
	/* the body starts after the end_header line; the ascii reader stays on
	 * that line, as in_begin() steps to the next line first */
	const uint8_t *body = in.t.p;
	while (body < in.t.end && *body != '\n')
		body++;
	if (body < in.t.end)
		body++;
	in.base = data;
	in.at = body;
	in.end = data + size;
	struct ply_layout l;
	TRY(find_elements(&p, &in, &l));
	if (!l.ve || !l.fe || l.ve->count == 0 || l.fe->count == 0)
		return err_input(name, in.t.line, "mesh has no triangles (need vertex and face elements)");
	TRY(find_props(name, in.t.line, &l));

	arena_temp tmp = arena_temp_begin(a);
	int r = 0;
	out->vertex_count = (uint32_t)l.ve->count;
	out->positions = arena_try_push(a, sizeof(float), 3u * (size_t)l.ve->count, 16);
	out->normals = l.normals ? arena_try_push(a, sizeof(float), 3u * (size_t)l.ve->count, 16) : NULL;
	if (!out->positions || (l.normals && !out->normals)) {
		err_input(name, 0, "%llu vertices do not fit: arena '%s' has %zu bytes left",
			  (unsigned long long)l.ve->count, a->name, arena_left(a));
		r = FAUST_EXIT_MEMORY;
		goto fail;
	}
	struct mesh_tris tl = {a, NULL, 0};
	for (uint32_t ei = 0; ei < p.element_count; ei++) {
		const struct ply_element *e = &p.elements[ei];
		for (uint64_t i = 0; i < e->count && r == 0; i++)
			r = read_instance(&in, &l, e, i, out, &tl);
		if (r)
			goto fail;
	}
	out->indices = tl.base;
	out->triangle_count = tl.count;
fail:
	return mesh_parsed(a, tmp, name, out, r);
}
