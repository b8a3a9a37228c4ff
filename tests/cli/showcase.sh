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
	--out "$T/traced.png" >"$T/log" 2>&1 && [ -s "$T/traced.png" ]; then
	ok "render --mode svgf --gbuffer trace"
else
	bad "render --mode svgf --gbuffer trace"; head -5 "$T/log"
fi
finish showcase
