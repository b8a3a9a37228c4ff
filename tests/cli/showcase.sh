#!/bin/sh
# showcase.sh: the reference renderer's final scene loads (341,052 triangles),
# shows its features, and renders headless in every mode with validation on.
# Needs the armadillo (tools/fetch-assets; make test fetches it).
set -u
. "$(dirname "$0")/../lib.sh"
S=scenes/showcase.scene
if [ ! -s assets/armadillo.off ] && [ -z "${FAUST_ASSETS:-}" ]; then
	bad "assets/armadillo.off missing: run tools/fetch-assets"; finish showcase
fi
info=$("$F" info --scene $S 2>&1)
echo "$info" | grep -q 'instances: 9 (341052 triangles)' && ok "info: 341052 triangles" || { bad "info"; echo "$info"; }
echo "$info" | grep -q 'lights moving    yes' && ok "info: the light moves" || bad "info: lights moving"
echo "$info" | grep -q 'TLAS             rebuilt every frame' && ok "info: TLAS rebuilt per frame" || bad "info: TLAS"
for mode in raw temporal svgf; do
	if "$F" render --validate --scene $S --size 48x36 --spp 1 --bounces 2 --frames 3 --mode $mode \
		--out "$T/$mode.png" >"$T/log" 2>&1 && [ -s "$T/$mode.png" ]; then
		ok "render --mode $mode"
	else
		bad "render --mode $mode"; head -5 "$T/log"
	fi
done
# the traced G-buffer: no raster of 341k triangles (lavapipe's cost here)
if "$F" render --validate --scene $S --size 48x36 --spp 1 --bounces 2 --frames 3 --mode svgf --gbuffer trace \
	--out "$T/traced.png" --memory-report --json >"$T/traced.json" 2>"$T/log" && [ -s "$T/traced.png" ]; then
	ok "render --mode svgf --gbuffer trace"
else
	bad "render --mode svgf --gbuffer trace"; head -5 "$T/log"
fi
# in the default arena (--arena-mib plan), fitted to the run: the BVH
# build's 65 MB peak with its 25% + 1 MiB, far from the old 512 MiB
if python3 -c '
import json, sys
h = json.load(open(sys.argv[1]))["host"]
M = 1 << 20
assert h["arena_mib"] == "plan" and h["fitted"], h
assert 60e6 < h["need"]["permanent"] < 80e6, h["need"]
assert h["capacity"] <= h["plan_bytes"] + 3 * 4096 and h["capacity"] < 128 * M, h
' "$T/traced.json" 2>"$T/log"; then ok "showcase: the arena is the plan's size"; else bad "showcase arena"; cat "$T/log"; fi
finish showcase
