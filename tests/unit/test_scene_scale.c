/* test_scene_scale: scene parsing grows linearly with the instance count.
 * 25,000 and 100,000 instances (every tenth with a two-key path, so the
 * key bookkeeping is in it too), best of three each: 4x the instances must
 * take less than 8x the time (a quadratic parser takes 16x). The absolute
 * time is a bench figure (README, Performance), not asserted here. */
#include "clock.h"
#include "scene.h"
#include "support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static char *
scene_text(uint32_t n, size_t *len)
{
	size_t cap = 64 + (size_t)n * 96;
	char *t = malloc(cap);
	size_t k = (size_t)snprintf(t, cap, "material white diffuse 0.7 0.7 0.7\nmesh box box\n");
	for (uint32_t i = 0; i < n; i++)
		k += (size_t)snprintf(t + k, cap - k, "instance i%u box white translate %u %u %u scale 0.4\n", i, i % 100,
				      i / 100 % 100, i / 10000);
	for (uint32_t i = 0; i < n; i += 10)
		k += (size_t)snprintf(t + k, cap - k, "key i%u 0 0 0 0\nkey i%u 1 1 0 0\n", i, i);
	*len = k;
	return t;
}

/* seconds for one parse of text */
static double
parse_once(arena *a, const char *text, size_t len, uint32_t n)
{
	a->pos = 0;
	struct scene s;
	double t0 = clock_now_s();
	int r = scene_parse(a, "scale.scene", ".", (const uint8_t *)text, len, &s);
	double dt = clock_now_s() - t0;
	CHECK(r == 0 && s.instance_count == n, "%u instances: rc %d, %u parsed", n, r, s.instance_count);
	CHECK(r == 0 && s.instances[n - 10].anim.key_count == 2 && s.instances[n - 10].anim.key_times[1] == 1.0f,
	      "the keys of instance %u", n - 10);
	return dt;
}

TEST(linear_in_instances)
{
	arena *a = test_arena(96 << 20);
	size_t l1, l4;
	char *s1 = scene_text(25000, &l1), *s4 = scene_text(100000, &l4);
	/* interleaved, best of five each: the machine is shared */
	double t1 = 1e30, t4 = 1e30;
	for (int rep = 0; rep < 5; rep++) {
		t1 = fmin(t1, parse_once(a, s1, l1, 25000));
		t4 = fmin(t4, parse_once(a, s4, l4, 100000));
	}
	printf("    25000 instances %.1f ms, 100000 instances %.1f ms: ratio %.2f (linear 4, quadratic 16)\n",
	       t1 * 1e3, t4 * 1e3, t4 / t1);
	CHECK(t4 < 8 * t1, "4x the instances took %.1fx the time", t4 / t1);
	free(s1);
	free(s4);
	free(a->base);
	free(a);
}

int
main(void)
{
	RUN(linear_in_instances);
	return test_summary("test_scene_scale");
}
