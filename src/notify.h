/* notify.h: readiness and liveness for the service manager (sd_notify(3),
 * libsystemd): READY=1 once the kiosk presents, STATUS= lines, WATCHDOG=1
 * from the loop that renders (so a hung GPU or a stuck wait stops the
 * pings and systemd restarts the unit), RELOADING=1 and STOPPING=1.
 * Without $NOTIFY_SOCKET (not under systemd) every call does nothing.
 * Does not: keep a thread, or ping on its own: a ping means the caller's
 * loop came round.
 * Lifetime: notify_init() once; the rest at any time after.
 */
#ifndef FAUST_NOTIFY_H
#define FAUST_NOTIFY_H

#include <stdbool.h>

/* Reads the watchdog interval systemd asked for ($WATCHDOG_USEC). */
void notify_init(void);
/* Whether the unit has a watchdog; its interval in seconds. */
bool notify_watchdog_enabled(double *interval_s);
/* READY=1 with a status line. */
void notify_ready(const char *status);
/* STATUS=... (a printf format). */
void notify_status(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* WATCHDOG=1, at most every quarter of the interval (cheap to call per frame). */
void notify_alive(void);
/* RELOADING=1 (SIGHUP), STOPPING=1 (a stop signal). */
void notify_reloading(void);
void notify_stopping(void);

#endif
