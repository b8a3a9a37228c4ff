/* notify.c: sd_notify for the kiosk (see notify.h). */
#include "notify.h"

#include "clock.h"

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <systemd/sd-daemon.h>

static double watchdog_s; /* 0: no watchdog */
static double last_ping;

void
notify_init(void)
{
	uint64_t usec = 0;
	/* > 0: the watchdog is on for this process (unset_environment 0: keep
	 * $WATCHDOG_USEC for a SIGHUP restart in the same process) */
	watchdog_s = sd_watchdog_enabled(0, &usec) > 0 ? (double)usec / 1e6 : 0.0;
	last_ping = -1e9;
}

bool
notify_watchdog_enabled(double *interval_s)
{
	if (interval_s)
		*interval_s = watchdog_s;
	return watchdog_s > 0;
}

void
notify_ready(const char *status)
{
	sd_notifyf(0, "READY=1\nSTATUS=%s", status);
}

void
notify_status(const char *fmt, ...)
{
	char buf[256];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(buf, sizeof(buf), fmt, ap);
	va_end(ap);
	sd_notifyf(0, "STATUS=%s", buf);
}

void
notify_alive(void)
{
	if (watchdog_s <= 0)
		return;
	double now = clock_now_s();
	if (now - last_ping < watchdog_s / 4)
		return;
	last_ping = now;
	sd_notify(0, "WATCHDOG=1");
}

void
notify_reloading(void)
{
	sd_notify(0, "RELOADING=1");
}

void
notify_stopping(void)
{
	sd_notify(0, "STOPPING=1");
}
