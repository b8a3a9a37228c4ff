/* sig.h: SIGINT and SIGTERM as a request to stop, and SIGHUP for whoever
 * asks for it (the kiosk's reload).
 *
 * The handlers only set flags; the commands poll sig_stop() between frames
 * or GPU submissions, finish or discard the output they are writing
 * (outfile.h: either the old file or the complete new one), say what was
 * done and return FAUST_EXIT_STOPPED (`run` exits 0: a signal is how a kiosk
 * stops). A second signal does not kill: the work between two polls is
 * bounded (renderer.c splits heavy frames), so the first one always wins.
 * Handlers are installed with SA_RESTART, so file writes and the driver's
 * own waits are not cut short; a thread that sleeps must poll (sig_sleep).
 * Does not: block signals, use signalfd, or touch SIGPIPE/SIGCHLD.
 * Lifetime: sig_install() once at start; the flags live for the process.
 */
#ifndef FAUST_SIG_H
#define FAUST_SIG_H

#include <stdbool.h>

/* Installs the SIGINT and SIGTERM handlers. */
void sig_install(void);
/* The signal that asked to stop (SIGINT or SIGTERM), 0 while none has. */
int sig_stop(void);
/* "SIGINT", "SIGTERM", "SIGHUP" or "signal N". */
const char *sig_name(int sig);
/* The hook for SIGHUP: catch it (on) or restore the default (off). */
void sig_watch_hup(bool on);
/* Whether SIGHUP arrived since the last call (clears it). */
bool sig_take_hup(void);
/* Sleeps s seconds, waking early (within 50 ms) when a stop is requested
 * or SIGHUP arrives; returns sig_stop(). */
int sig_sleep(double s);
/* Tests: acts as if sig had been delivered. */
void sig_raise_for_test(int sig);

#endif
