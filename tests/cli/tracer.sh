#!/bin/sh
# tracer.sh: --tracer as the user meets it: faust devices lists the tracers,
# both tracers render (validation on: FAUST_VALIDATE from run-all), the
# board key sets it, bench runs both side by side, and wrong uses fail with
# one line and exit 2.
set -u
. "$(dirname "$0")/../lib.sh"
R="--size 16x12 --frames 1 --spp 1 --bounces 2"

expect devices-lists-tracers 0 'llvmpipe.* pipeline, compute +compute$' -- "$F" devices
expect devices-texel-limit 0 '^ +compute tracer: texel-buffer loads up to [0-9]+ texels a view, storage buffers beyond$' -- "$F" devices
expect render-pipeline 0 '' -- "$F" render $R --tracer pipeline --out "$T/p.png"
expect render-compute 0 '' -- "$F" render $R --tracer compute --out "$T/c.png"
expect render-compute-svgf-traced 0 '' -- "$F" render $R --tracer compute --mode svgf --gbuffer trace --nee --out "$T/s.png"
printf 'name = t\ntracer = compute\n' > "$T/board.conf"
expect board-key 0 '^tracer = compute +# .*board.conf:2$' -- "$F" settings --board "$T/board.conf"
expect board-key-renders 0 '' -- "$F" render $R --board "$T/board.conf" --out "$T/b.png"
printf 'name = t\ntracer = warp\n' > "$T/bad.conf"
expect board-key-bad 3 "bad.conf:2: tracer: 'warp' is not one of auto, pipeline, compute, both" -- "$F" render $R --board "$T/bad.conf"
expect bad-value 2 "--tracer: 'warp' is not one of auto, pipeline, compute, both" -- "$F" render $R --tracer warp
expect both-only-in-bench 2 '^faust: --tracer both: only faust bench runs both tracers$' -- "$F" render $R --tracer both
expect bench-both 0 'compute vs pipeline, interleaved frames' -- "$F" bench --size 16x12 --spp 1 --bounces 1 --frames 2 --mode raw --tracer both
expect info-bvh 0 'compute tracer BVH .* built in [0-9]+ ms' -- "$F" info
finish tracer_cli
