#!/bin/sh
# sigterm.sh: SIGTERM stops faust within 2 s at a heavy setting. A frame of
# 320x240 at 64 spp and 32 bounces takes tens of seconds on lavapipe; its
# trace goes out in tiles of about 0.25 s (renderer.c, >>split), so the stop
# request waits for one tile. render: exit 10, the output not written; run
# (the kiosk): exit 0. The bound is the product's requirement (systemd's
# stop timeout), not a speed figure. The latency runs are without the
# validation layer (its own teardown checks are not the product's stop
# time); the tile identity runs below are validated.
set -u
. "$(dirname "$0")/../lib.sh"
now() { date +%s.%N; }
# latency NAME WANT_CODE command...: signal 3 s in (into the first frame)
latency() {
	name=$1 want=$2; shift 2
	env -u FAUST_VALIDATE "$@" >"$T/out" 2>"$T/err" &
	pid=$!
	sleep 3
	t0=$(now)
	kill -TERM $pid
	wait $pid; rc=$?
	dt=$(echo "$(now) - $t0" | bc)
	if [ $rc -eq "$want" ] && [ "$(echo "$dt <= 2.0" | bc)" = 1 ]; then ok "$name (${dt} s, exit $rc)"; else
		bad "$name" "exit $rc (want $want) after ${dt} s: $(tail -n 3 "$T/err")"; fi
}
HEAVY="--size 320x240 --spp 64 --bounces 32"
latency render-heavy 10 "$F" render $HEAVY --frames 2 --out "$T/heavy.png"
if [ ! -e "$T/heavy.png" ] && ! ls -A "$T" | grep -q '\.tmp$'; then ok render-heavy-nothing-written; else
	bad render-heavy-nothing-written "$(ls -A "$T")"; fi
latency run-heavy 0 "$F" run --present headless $HEAVY --mode svgf
# tiles change nothing: the same frames traced one pixel-run at a time
# (FAUST_TEST_SUBMIT_S: a budget of 30 us a submission) are bit-identical
for m in "raw --nee" "svgf --gbuffer trace --split-lighting --nee"; do
	FAUST_TEST_SUBMIT_S=1e9 "$F" render --validate --mode $m --size 24x18 --spp 2 --bounces 3 --frames 2 --out "$T/one.pfm" 2>"$T/err"
	FAUST_TEST_SUBMIT_S=3e-5 "$F" render --validate --mode $m --size 24x18 --spp 2 --bounces 3 --frames 2 --out "$T/tiles.pfm" 2>>"$T/err"
	if cmp -s "$T/one.pfm" "$T/tiles.pfm" && [ -s "$T/one.pfm" ]; then ok "tiles-identical ($m)"; else
		bad "tiles-identical ($m)" "$(head -c 300 "$T/err")"; fi
done
finish sigterm
