/* main.c: faust's commands. Each one: reserve the arena, load what it
 * needs, do its job, tear down in reverse, exit with an FAUST_EXIT_* code. */
#include "accel.h"
#include "bench.h"
#include "bvh.h"
#include "board.h"
#include "cli.h"
#include "clock.h"
#include "compare.h"
#include "err.h"
#include "gpu.h"
#include "help.h"
#include "image.h"
#include "mem.h"
#include "notify.h"
#include "present.h"
#include "accuracy.h"
#include "reference.h"
#include "memreport.h"
#include "dump.h"
#include "renderer.h"
#include "scene.h"
#include "selftest.h"
#include "sig.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>


static bool
ends_with(const char *s, const char *suffix)
{
	size_t n = strlen(s), k = strlen(suffix);
	return n >= k && strcmp(s + n - k, suffix) == 0;
}

/* Writes the renderer's current output to path (PNG or PFM by extension). */
static int
write_output(struct renderer *r, struct mem *m, const char *path)
{
	const uint8_t *ldr;
	const float *hdr;
	TRY(renderer_read(r, &ldr, &hdr));
	if (ends_with(path, ".pfm"))
		return image_write_pfm(path, hdr, r->o.width, r->o.height, 4, r->o.width * 4);
	return image_write_png(&m->driver, path, ldr, r->o.width, r->o.height, r->o.width * 4);
}

/* pattern with its one %d replaced by the frame number */
static void
frame_path(char *buf, size_t cap, const char *pattern, uint32_t frame)
{
	const char *at = strstr(pattern, "%d");
	snprintf(buf, cap, "%.*s%u%s", (int)(at - pattern), pattern, frame, at + 2);
}

static int
check_out_path(const char *out)
{
	if (!ends_with(out, ".png") && !ends_with(out, ".pfm"))
		return err_fail(FAUST_EXIT_USAGE, "--out %s: the file must end in .png or .pfm", out);
	const char *pct = strchr(out, '%');
	if (pct && (strchr(pct + 1, '%') || !strstr(out, "%d")))
		return err_fail(FAUST_EXIT_USAGE, "--out %s: at most one %%d pattern", out);
	return 0;
}

/* What a stopped render leaves: every file it wrote is complete, the one it
 * was about to write is not touched. */
static void
report_stop(const struct cli *c, uint32_t done, bool each)
{
	fprintf(stderr, "faust: render: stopped by %s after %u of %u frames; ", sig_name(sig_stop()), done,
		c->frames);
	if (each && done > 0)
		fprintf(stderr, "frames 0 to %u written (%s), the rest not\n", done - 1, c->out);
	else
		fprintf(stderr, "%s not written%s\n", c->out, c->dump_dir ? " (--dump: index.json lists the frames written)" : "");
}

static int
cmd_render(struct cli *c, struct mem *m, struct gpu *g)
{
	TRY(check_out_path(c->out));
	if (c->compare)
		return compare_run(c, m, g);
	struct dump dp; /* --view, --dump */
	TRY(dump_prepare(&dp, c->view, c->dump_dir, &c->render));
	struct scene s;
	TRY(scene_open(&m->permanent, c->scene, &s));
	struct renderer r;
	c->render.time_end = (double)(c->frames - 1) * s.time_step;
	TRY(renderer_create(&r, g, m, &s, &c->render));
	struct memreport rep;
	int st = c->memory_report ? memreport_renderer_prepare(&rep, &r) : 0; /* its second plan: before the fit */
	bool each = strchr(c->out, '%') != NULL;
	bool tty = isatty(STDERR_FILENO);
	double start = clock_now_s();
	uint32_t done = 0; /* frames rendered (and, with %d, written) */
	for (uint32_t f = 0; f < c->frames && st == 0; f++) {
		double t = (double)f * s.time_step;
		double prev = f == 0 ? t : t - s.time_step;
		st = renderer_frame(&r, t, prev);
		if (f == 0) /* set up: the first frame's driver allocations measured too */
			mem_fit(m, renderer_frame_scratch(&r), dump_host_bytes(&dp, r.o.width, r.o.height));
		if (st == 0)
			st = dump_frame(&dp, &r, m, f);
		if (st == 0 && each) {
			char path[1024];
			frame_path(path, sizeof(path), c->out, f);
			st = write_output(&r, m, path);
		}
		if (st == 0)
			done = f + 1;
		if (tty) {
			double el = clock_now_s() - start;
			double eta = el / (f + 1) * (c->frames - f - 1);
			fprintf(stderr, "\rframe %u/%u  %.1f s elapsed  ETA %.1f s ", f + 1, c->frames, el, eta);
		}
	}
	if (tty)
		fputc('\n', stderr);
	if (st == FAUST_EXIT_STOPPED)
		report_stop(c, done, each);
	if (st == 0 && !each)
		st = dp.view ? dump_write_view(&dp, &r, m, c->out) : write_output(&r, m, c->out);
	if (dump_finish(&dp) != 0 && st == 0)
		st = FAUST_EXIT_IO;
	if (st == 0 && c->memory_report)
		st = memreport_renderer_print(stdout, &rep, &r, c->json);
	renderer_destroy(&r);
	return st;
}

static int
cmd_memreport(struct cli *c, struct mem *m, struct gpu *g)
{
	struct scene s;
	TRY(scene_open(&m->permanent, c->scene, &s));
	struct memreport_options mo = {.json = c->json, .sizes = c->sizes, .svg = c->svg};
	return memreport_command(g, m, &s, &c->render, &mo);
}

/* >>run: the kiosk */
static void
sleep_until(double t)
{
	double d = t - clock_now_s();
	if (d > 0)
		sig_sleep(d);
}

/* >>soak: the counters that must stay flat in a kiosk */
struct soak_counters {
	size_t arena_pos, frame_peak;
	size_t heap_live, heap_current;
	uint64_t heap_allocs;
	uint32_t device_allocations;
	long rss_kb;
};

static long
rss_kb(void)
{
	long pages = 0, resident = 0;
	FILE *f = fopen("/proc/self/statm", "r");
	if (f) {
		if (fscanf(f, "%ld %ld", &pages, &resident) != 2)
			resident = 0;
		fclose(f);
	}
	return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

static int
soak_sample(struct mem *m, struct gpu *g, struct soak_counters *c)
{
	VK_CHECK(vkDeviceWaitIdle(g->device));
	/* lavapipe's queue thread may free its last submit's allocation just
	 * after the device goes idle: let it settle (at most 100 ms) */
	size_t live = SIZE_MAX;
	for (int i = 0; i < 100 && live != m->driver.stats.live; i++) {
		live = m->driver.stats.live;
		struct timespec ts = {0, 1000000};
		nanosleep(&ts, NULL);
	}
	c->arena_pos = m->permanent.pos;
	c->frame_peak = m->frame.peak;
	c->heap_live = m->driver.stats.live;
	c->heap_current = m->driver.stats.current;
	c->heap_allocs = m->driver.stats.allocs;
	c->device_allocations = g->device_allocations;
	c->rss_kb = rss_kb();
	return 0;
}

static bool
soak_report(const struct soak_counters *a, const struct soak_counters *b, uint64_t frames)
{
	fprintf(stderr, "soak: %-24s %14s %14s\n", "counter", "frame 10", "end");
	fprintf(stderr, "soak: %-24s %14zu %14zu\n", "permanent arena bytes", a->arena_pos, b->arena_pos);
	fprintf(stderr, "soak: %-24s %14zu %14zu\n", "frame arena peak", a->frame_peak, b->frame_peak);
	fprintf(stderr, "soak: %-24s %14zu %14zu\n", "driver heap live", a->heap_live, b->heap_live);
	fprintf(stderr, "soak: %-24s %14zu %14zu\n", "driver heap bytes", a->heap_current, b->heap_current);
	fprintf(stderr, "soak: %-24s %14u %14u\n", "device allocations", a->device_allocations, b->device_allocations);
	fprintf(stderr, "soak: %-24s %14ld %14ld\n", "resident KiB", a->rss_kb, b->rss_kb);
	double per = frames > 10 ? (double)(b->heap_allocs - a->heap_allocs) / (double)(frames - 10) : 0;
	fprintf(stderr, "soak: driver heap churn %.1f alloc+free pairs per frame (freed within the frame)\n", per);
	fprintf(stderr, "soak: resident memory %+.3f KiB per frame over %llu frames\n",
		frames > 10 ? (double)(b->rss_kb - a->rss_kb) / (double)(frames - 10) : 0.0,
		(unsigned long long)(frames - 10));
	bool flat = a->arena_pos == b->arena_pos && a->frame_peak == b->frame_peak && a->heap_live == b->heap_live &&
		    a->heap_current == b->heap_current && a->device_allocations == b->device_allocations;
	fprintf(stderr, "soak: %s\n", flat ? "flat: no arena, driver-heap or device allocation after frame 10"
					   : "GREW after frame 10");
	return flat;
}

/* >>reload: SIGHUP reads argv and the board again and restarts run in
 * this process (main's loop); a status, never an exit code */
#define RUN_RELOAD 100
_Static_assert(RUN_RELOAD > FAUST_EXIT_STOPPED, "RUN_RELOAD is no exit code");
static int saved_argc;
static char **saved_argv;

static int load_settings(struct cli *c, int argc, char **argv, arena *board_arena);

/* SIGHUP: RUN_RELOAD if the command line and the board, read again, are
 * good; else 0 (logged: the running profile stays). */
static int
reload_requested(void)
{
	static uint8_t scratch[64 << 10];
	static struct cli fresh;
	arena a;
	arena_init(&a, "board check", scratch, sizeof(scratch));
	fprintf(stderr, "faust: SIGHUP: reading the board profile again\n");
	if (load_settings(&fresh, saved_argc, saved_argv, &a) != 0) {
		fprintf(stderr, "faust: SIGHUP: the profile above does not load; the running one stays\n");
		return 0;
	}
	notify_reloading();
	return RUN_RELOAD;
}

/* No display yet (exit 7 from present_open): with --wait-display, try again
 * with a backoff from 0.5 s doubling up to WAIT_DISPLAY_MAX_S, logging each
 * try, pinging the watchdog, until a display comes, a stop signal or SIGHUP. */
#define WAIT_DISPLAY_MAX_S 8.0
static int
open_display(struct present *p, struct mem *m, struct gpu *g, const struct present_options *po, bool wait)
{
	double delay = 0.5;
	for (uint32_t tries = 1;; tries++) {
		arena_temp t = arena_temp_begin(&m->permanent);
		int st = present_open(p, &m->permanent, g, po);
		if (st != FAUST_EXIT_DISPLAY || !wait)
			return st;
		present_close(p);
		arena_temp_end(t); /* a failed try leaves nothing behind */
		if (tries == 1)
			notify_ready("waiting for a display");
		fprintf(stderr, "faust: no display yet (try %u); trying again in %.1f s (--wait-display)\n", tries, delay);
		notify_status("waiting for a display (try %u)", tries);
		for (double end = clock_now_s() + delay; clock_now_s() < end && !sig_stop();) {
			notify_alive();
			sig_sleep(end - clock_now_s() < 1.0 ? end - clock_now_s() : 1.0);
			if (sig_take_hup() && reload_requested() == RUN_RELOAD)
				return RUN_RELOAD;
		}
		if (sig_stop())
			return FAUST_EXIT_STOPPED;
		delay = delay * 2 < WAIT_DISPLAY_MAX_S ? delay * 2 : WAIT_DISPLAY_MAX_S;
	}
}

/* run's stats line, every --stats-every seconds, and the same to systemd */
static void
print_stats(const struct renderer *r, const struct present *p, uint64_t f, uint64_t frames, double el)
{
	fprintf(stderr, "faust: %llu frames, %.1f fps, %.1f ms/frame (GPU trace %.1f ms), %llu presented%s\n",
		(unsigned long long)f, frames / el, 1000.0 * el / frames, r->last_ms[RENDER_TIMER_TRACE],
		(unsigned long long)p->frames, p->display_lost ? ", display lost" : "");
	notify_status("%.1f fps, %llu frames presented%s", frames / el, (unsigned long long)p->frames,
		      p->display_lost ? ", display lost" : "");
}

/* --hold: keep the last frame on screen until a stop signal (or SIGHUP) */
static int
hold_frame(struct present *p, uint64_t f)
{
	int st = 0;
	if (p->kms)
		st = kms_wait(p->kms); /* the board test takes its screendump now */
	fprintf(stderr, "faust: holding frame %llu on screen\n", (unsigned long long)f);
	while (!sig_stop() && st == 0) {
		sig_sleep(1.0);
		if (sig_take_hup())
			st = reload_requested();
	}
	return st;
}

static int
cmd_run(struct cli *c, struct mem *m, struct gpu *g)
{
	struct scene s;
	TRY(scene_open(&m->permanent, c->scene, &s));
	sig_watch_hup(true);
	notify_init();
	struct present p;
	struct present_options po = {.backend = c->present, .card = c->card, .connector = c->connector,
				     .mode = c->display_mode, .route = c->present_route};
	int ds = open_display(&p, m, g, &po, c->wait_display);
	if (ds != 0)
		present_close(&p); /* a failed open may have made part of it */
	if (ds == FAUST_EXIT_STOPPED)
		return 0; /* stopped while waiting: a kiosk's clean stop */
	if (ds != 0)
		return ds;
	struct render_options ro = c->render;
	/* the clock or frame x step; a kiosk without an end is checked for 10^9 s (31 years) */
	uint32_t frames = c->soak ? c->soak : c->frames;
	ro.time_end = c->fixed_time && frames ? (double)frames * s.time_step : c->duration_s ? (double)c->duration_s : 1e9;
	if (p.backend == PRESENT_KMS || p.backend == PRESENT_VK_DISPLAY) {
		ro.display_width = p.width;
		ro.display_height = p.height;
		ro.display_device_copy = p.backend == PRESENT_VK_DISPLAY;
	}
	struct renderer r;
	int st = renderer_create(&r, g, m, &s, &ro);
	if (st == 0)
		st = present_create(&p, &r);
	if (st != 0) { /* in mirror order, like the end of the run below */
		present_destroy(&p);
		if (r.init_done)
			renderer_destroy(&r);
		present_close(&p);
		return st;
	}
	char desc[256];
	present_describe(&p, desc, sizeof(desc));
	fprintf(stderr, "faust: run: %s, %s, %ux%u, %u spp, %u bounces; board %s; present: %s; arena: %s\n",
		g->props.deviceName, s.name, ro.width, ro.height, ro.spp, ro.bounces, c->board_path ? c->board_path : "none",
		desc, m->plan ? "the plan's (after the first frame)" : "--arena-mib");
	double start = clock_now_s(), last_stats = start, prev_t = 0;
	uint64_t f = 0, stats_frames = 0;
	struct soak_counters soak_start = {0}, soak_end = {0};
	if (c->soak)
		c->frames = c->soak;
	while (!sig_stop() && st == 0) {
		if (c->soak && f == 10 && (st = soak_sample(m, g, &soak_start)) != 0)
			break;
		double t = c->fixed_time ? (double)f * s.time_step : clock_now_s() - start;
		st = renderer_frame(&r, t, f ? prev_t : t);
		if (st == FAUST_EXIT_STOPPED)
			break; /* mid-frame: that frame is dropped */
		if (st == 0)
			st = present_frame(&p, &r);
		prev_t = t;
		f++;
		if (f == 1 && m->plan) { /* set up: the first frame presented, its allocations measured */
			mem_fit(m, renderer_frame_scratch(&r), 0);
			fprintf(stderr, "faust: arena fitted to the plan: %.2f MiB (permanent %.2f, frame %.2f, driver heap %.2f)\n",
				(double)mem_capacity(m) / 1048576.0, (double)m->permanent.cap / 1048576.0,
				(double)m->frame.cap / 1048576.0, (double)m->driver.size / 1048576.0);
		}
		stats_frames++;
		if (f == 1)
			notify_ready("presenting");
		notify_alive();
		if (sig_take_hup() && st == 0 && (st = reload_requested()) != 0)
			break;
		if (c->fps_cap)
			sleep_until(start + (double)f / c->fps_cap);
		double now = clock_now_s();
		if (now - last_stats >= c->stats_every_s) {
			print_stats(&r, &p, f, stats_frames, now - last_stats);
			last_stats = now;
			stats_frames = 0;
		}
		if ((c->frames && f >= c->frames) || (c->duration_s && now - start >= c->duration_s))
			break;
	}
	if (st == 0 && c->soak && f > 10) {
		st = soak_sample(m, g, &soak_end);
		if (st == 0 && !soak_report(&soak_start, &soak_end, f))
			st = FAUST_EXIT_FAIL;
	}
	if (st == 0 && c->hold)
		st = hold_frame(&p, f);
	if (st == FAUST_EXIT_STOPPED)
		st = 0; /* a signal is how a kiosk stops */
	if (st != RUN_RELOAD)
		notify_stopping();
	fprintf(stderr, "faust: stopped%s%s after %llu frames (%.1f s)%s\n", sig_stop() ? " by " : "",
		sig_stop() ? sig_name(sig_stop()) : "", (unsigned long long)f, clock_now_s() - start,
		st == RUN_RELOAD ? "; restarting with the profile read again (SIGHUP)" : "");
	/* the mirror of open, renderer_create, present_create */
	present_destroy(&p);
	renderer_destroy(&r);
	present_close(&p); /* restores the CRTC it found */
	return st;
}

static int
cmd_info(struct cli *c, struct mem *m)
{
	struct scene s;
	TRY(scene_open(&m->permanent, c->scene, &s));
	struct scene_features f;
	scene_features_of(&s, &f);
	printf("scene: %s\n", s.name);
	printf("meshes: %u (%llu triangles)\ninstances: %u (%llu triangles)\nmaterials: %u\n", s.mesh_count,
	       (unsigned long long)f.unique_triangles, s.instance_count, (unsigned long long)f.triangles,
	       s.material_count);
	printf("features:\n");
	printf("  mirrors          %s\n", f.mirrors ? "yes" : "no");
	printf("  emissive         %s\n", f.emissive ? "yes" : "no");
	printf("  instances moving %s\n", f.instances_moving ? "yes" : "no");
	printf("  lights moving    %s\n", f.lights_moving ? "yes" : "no");
	printf("  camera moving    %s\n", f.camera_moving ? "yes" : "no");
	printf("variants:\n");
	printf("  path tracer      mirrors=%s emissive=%s\n", f.mirrors ? "on" : "off", f.emissive ? "on" : "off");
	printf("  TLAS             %s\n", !f.anything_moving                    ? "built once"
					 : s.instance_count <= ACCEL_REBUILD_MAX ? "rebuilt every frame (--tlas auto)"
										   : "refitted every frame (--tlas auto)");
	/* the compute tracer's BVH, built here on the host as at load */
	struct bvh b;
	struct timespec c0, c1;
	double t0 = clock_now_s();
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
	TRY(bvh_build(&b, &m->permanent, &s));
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
	double ms = (clock_now_s() - t0) * 1e3;
	double cpu_ms = (double)(c1.tv_sec - c0.tv_sec) * 1e3 + (double)(c1.tv_nsec - c0.tv_nsec) * 1e-6;
	uint32_t flat = 0;
	for (uint32_t i = 0; i < s.instance_count; i++)
		flat += b.flat[i];
	printf("compute tracer BVH (binned SAH, one thread): built in %.0f ms (%.0f ms CPU) on this host\n", ms, cpu_ms);
	printf("  nodes %u, triangles %u (%.2f MiB), deepest tree %u levels\n", b.node_count, b.tri_count,
	       (double)((size_t)b.node_count * sizeof(struct BvhNode) + (size_t)b.tri_count * sizeof(struct BvhTri)) /
		       1048576.0,
	       b.depth);
	if (b.world.root != BVH_NO_TREE)
		printf("  static world tree: %u instances, %u nodes, SAH cost %.1f\n", flat, b.world.node_count,
		       (double)b.world.sah);
	for (uint32_t i = 0; i < s.mesh_count; i++)
		if (b.mesh[i].root != BVH_NO_TREE)
			printf("  mesh %-10s %u triangles, %u nodes, depth %u, SAH cost %.1f\n", s.meshes[i].name,
			       s.meshes[i].triangle_count, b.mesh[i].node_count, b.mesh[i].depth, (double)b.mesh[i].sah);
	return 0;
}

/* The command line, then the board, then the checks between them. */
static int
load_settings(struct cli *c, int argc, char **argv, arena *board_arena)
{
	TRY(cli_parse(c, argc, argv));
	if (c->board && !c->help && !c->version && c->command != CLI_CMD_HELP)
		TRY(board_load(board_arena, c->board, c));
	return cli_finish(c);
}

static int
faust_main(int argc, char **argv)
{
	struct cli c;
	/* the board profile is read before the arena exists (it may size it):
	 * into static scratch, kept for the whole run (its strings are used) */
	static uint8_t board_scratch[64 << 10];
	static arena board_arena;
	arena_init(&board_arena, "board", board_scratch, sizeof(board_scratch));
	int st = load_settings(&c, argc, argv, &board_arena);
	if (st != 0)
		return st;
	if (c.version) {
		help_version(stdout);
		return 0;
	}
	if (c.help || c.command == CLI_CMD_HELP) {
		if (c.man)
			help_man(stdout);
		else if (c.board_keys)
			help_board_keys(stdout);
		else
			help_usage(stdout, c.help ? c.command : c.help_command);
		return 0;
	}
	if (c.command == CLI_CMD_SETTINGS) {
		help_settings(stdout, &c);
		return 0;
	}
	struct mem m;
	TRY(mem_init(&m, c.arena_mib));
	if (c.command == CLI_CMD_DEVICES) {
		st = gpu_list_devices(stdout, &m.driver);
	} else if (c.command == CLI_CMD_INFO) {
		st = cmd_info(&c, &m);
	} else {
		struct gpu g;
		struct gpu_options go = {.device = c.device, .validate = c.validate,
					 .display = c.command == CLI_CMD_RUN && (c.present == PRESENT_AUTO ||
										 c.present == PRESENT_VK_DISPLAY)};
		go.tracer = c.render.tracer;
		if (go.tracer == GPU_TRACER_BOTH && c.command != CLI_CMD_BENCH) {
			mem_finish(&m);
			return err_fail(FAUST_EXIT_USAGE, "--tracer both: only faust bench runs both tracers");
		}
		if (c.render.atrous_kernel == SVGF_KERNEL_ALL && c.command != CLI_CMD_BENCH) {
			mem_finish(&m);
			return err_fail(FAUST_EXIT_USAGE, "--atrous-kernel all: only faust bench runs every kernel");
		}
		st = gpu_create(&g, &m.driver, &go);
		/* only the commands that read frames back plan the buffers for it */
		c.render.no_readback = c.command == CLI_CMD_RUN || c.command == CLI_CMD_BENCH ||
				       (c.command == CLI_CMD_MEMREPORT && !c.memreport_readback);
		if (st == 0)
			st = c.command == CLI_CMD_MEMREPORT ? cmd_memreport(&c, &m, &g)
			     : c.command == CLI_CMD_BENCH   ? bench_run(&c, &m, &g)
			     : c.command == CLI_CMD_RUN     ? cmd_run(&c, &m, &g)
			     : c.command == CLI_CMD_SELFTEST ? selftest_run(&c, &m, &g)
			     : c.command == CLI_CMD_REFERENCE ? reference_run(&c, &m, &g)
			     : c.command == CLI_CMD_ACCURACY ? accuracy_run(&c, &m, &g)
							    : cmd_render(&c, &m, &g);
		int st2 = gpu_destroy(&g);
		if (st == 0)
			st = st2;
	}
	mem_finish(&m);
	if (st == FAUST_EXIT_STOPPED)
		fprintf(stderr, "faust: stopped by %s before the work was done (exit %d)\n", sig_name(sig_stop()), st);
	return st;
}

int
main(int argc, char **argv)
{
	sig_install(); /* before the driver's threads exist: they inherit nothing to undo */
	saved_argc = argc;
	saved_argv = argv;
	int st;
	/* SIGHUP in run: everything is torn down in mirror order (the display
	 * restored, the device and the arena released), then built again */
	while ((st = faust_main(argc, argv)) == RUN_RELOAD)
		;
	return st;
}
