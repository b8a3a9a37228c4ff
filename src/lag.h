/* lag.h: faust accuracy --lag SCENE: how long the filter's history lags
 * behind the lighting (the question temporal gradients answer, grad.h).
 *
 * SCENE's lighting changes over time: abruptly at frame --lag-change K (a
 * light switched off, scenes/light-off.scene; a light jumping,
 * light-jump.scene), or continuously (--lag-change 0: the showcase's moving
 * light). It is rendered for --frames frames (from time 0, frame f at
 * f x time_step) through svgf without and then with --temporal-gradients,
 * with the first value of each of accuracy's --spp, --bounces, --nee,
 * --iterations, --history-tap, --color-alpha and --taa lists; every frame
 * is compared with that frame's converged reference (NEE, the runs'
 * bounces, LAG_REF_SPP spp; rendered once per distinct scene state: a
 * frame whose matrices, emissions and camera equal the last frame's reuses
 * its reference) by the RMSE of the tonemapped images (metrics_tonemap:
 * what the display shows; a linear RMSE is the directly seen emitter's
 * edges, radiance 17 and more, wherever a light moves).
 * Per configuration: RMSE per frame; with a change, the static level (the
 * mean RMSE over the last LAG_STATIC_FRAMES of LAG_STILL_FRAMES frames
 * rendered at the last frame's time from the start: the error the filter
 * settles at under the new lighting), the threshold (LAG_SLACK x plain
 * svgf's static level + LAG_FLOOR x the change's size, the RMSE between
 * the references before and after it: a black room after a light is
 * switched off has a static level of 0; the same threshold for both) and
 * the lag: frames from K until the RMSE is under the threshold and stays
 * there (counting K itself: 1 = the change's own frame is already there),
 * besides the mean RMSE from K on and over the LAG_STATIC_FRAMES before it
 * (the scene still until then: gradients must not cost accuracy there);
 * without a change, the mean RMSE after LAG_WARMUP frames and over the
 * last LAG_STATIC_FRAMES beside the still run's at the last frame's time
 * (what a filter without lag would reach there: the bound on what
 * gradients can gain under the motion). GPU ms per frame: the median of the per-pass
 * timestamps' sum after ACCURACY_WARMUP frames, both runs in one process.
 * Writes DIR/lag.md, lag.json and lag.csv (RMSE per frame).
 * References are kept as DIR/lag-reference-F.pfm (and its sidecar) and
 * reused by a later run whose settings fit (reference_fits).
 * Does not: move the camera for the comparison's sake.
 * Lifetime: everything lives in the permanent arena until the command ends.
 */
#ifndef FAUST_LAG_H
#define FAUST_LAG_H

#include "cli.h"

#define LAG_REF_SPP 256u       /* per-frame references: each converged well below the runs' error */
#define LAG_STILL_FRAMES 24    /* the still run after the change's lighting: alpha 0.2 has settled */
#define LAG_STATIC_FRAMES 4    /* the static level: its last frames */
#define LAG_SLACK 1.1          /* recovered: within 10% of plain svgf's static level ... */
#define LAG_FLOOR 0.01         /* ... plus 1% of the change (plain svgf at alpha 0.2: 0.8^20 = 1.2% after 20 frames) */
#define LAG_WARMUP 8           /* continuous motion: frames left out of the mean (the history fills) */
#define LAG_DEFAULT_FRAMES 48
#define LAG_EMITTER_SPP 16u    /* the seen emitters' image (no bounce): which pixels show an emitter at all */
#define LAG_EMITTER_PX 1       /* masked around them too: the TAA's 3x3 neighbourhood reaches that far */

int lag_run(struct cli *c, struct mem *m, struct gpu *g);

#endif
