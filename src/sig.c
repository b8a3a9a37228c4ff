/* sig.c: stop and reload requests from signals (see sig.h). */
#include "sig.h"

#include "clock.h"

#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static volatile sig_atomic_t stop_signal;
static volatile sig_atomic_t hup_seen;

static void
on_signal(int sig)
{
	if (sig == SIGHUP)
		hup_seen = 1;
	else if (!stop_signal)
		stop_signal = sig;
}

static void
catch(int sig, void (*handler)(int))
{
	struct sigaction sa;
	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = handler;
	sa.sa_flags = SA_RESTART;
	sigemptyset(&sa.sa_mask);
	sigaction(sig, &sa, NULL);
}

void
sig_install(void)
{
	catch(SIGINT, on_signal);
	catch(SIGTERM, on_signal);
}

int
sig_stop(void)
{
	return stop_signal;
}

const char *
sig_name(int sig)
{
	static char buf[24];
	switch (sig) {
	case SIGINT: return "SIGINT";
	case SIGTERM: return "SIGTERM";
	case SIGHUP: return "SIGHUP";
	default: snprintf(buf, sizeof(buf), "signal %d", sig); return buf;
	}
}

void
sig_watch_hup(bool on)
{
	catch(SIGHUP, on ? on_signal : SIG_DFL);
}

bool
sig_take_hup(void)
{
	bool seen = hup_seen != 0;
	hup_seen = 0;
	return seen;
}

int
sig_sleep(double s)
{
	/* nanosleep returns early on a signal only in the thread that took it:
	 * the driver's threads may take it instead, so poll */
	double end = clock_now_s() + s;
	for (double left = s; left > 0 && !stop_signal && !hup_seen; left = end - clock_now_s()) {
		double d = left < 0.05 ? left : 0.05;
		struct timespec ts = {0, (long)(d * 1e9)};
		nanosleep(&ts, NULL);
	}
	return stop_signal;
}

void
sig_raise_for_test(int sig)
{
	on_signal(sig);
}
