/* clock.h: the monotonic clock, in seconds, for frame pacing, timeouts and
 * progress (never for the GPU timings: those come from timestamp queries). */
#ifndef FAUST_CLOCK_H
#define FAUST_CLOCK_H

double clock_now_s(void);

#endif
