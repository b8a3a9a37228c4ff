#!/bin/sh
# render.sh: faust's command line: usage errors, a missing device, a too-small
# arena, and a real render, each with its message and documented exit code.
set -u
. "$(dirname "$0")/../lib.sh"

expect no-command-is-the-kiosk 7 'no DRM device .*use --present headless' -- "$F"
# lavapipe's loader lists no VK_KHR_display; auto falls through to kms (above)
expect vk-display-on-lavapipe 7 'no Vulkan driver here offers VK_KHR_display .*use --present kms' -- "$F" run --present vk-display
expect vk-display-bad-mode 2 "--display-mode: 'huge' is not preferred, WxH or WxH@Hz" -- "$F" run --present vk-display --display-mode huge
expect vk-display-validated 7 'offers VK_KHR_display' -- "$F" run --present vk-display --validate
# radv's manifest makes the loader list VK_KHR_display, but there is no AMD
# GPU and no /dev/dri: the extension with zero displays
ICDS=/usr/share/vulkan/icd.d
if [ -e $ICDS/radeon_icd.json ] && [ ! -e /dev/dri/card0 ]; then
	expect vk-display-no-display 7 '^faust: no display on llvmpipe.*: use --present kms or headless$' -- \
		env VK_DRIVER_FILES=$ICDS/lvp_icd.json:$ICDS/radeon_icd.json "$F" run --present vk-display
	expect auto-without-display-is-kms 7 'no DRM device .*use --present headless' -- \
		env VK_DRIVER_FILES=$ICDS/lvp_icd.json:$ICDS/radeon_icd.json "$F" run
else
	echo "SKIP: vk-display with zero displays needs radv's ICD manifest and no /dev/dri"
fi
expect help 0 'exit codes' -- "$F" help
expect render-help 0 '--spp N' -- "$F" render --help
expect unknown-command 2 "unknown command 'frobnicate'" -- "$F" frobnicate
expect unknown-option 2 "unknown option '--nope'" -- "$F" render --nope
expect bad-pixel-filter 2 "--pixel-filter: 'tent' is not one of box, gaussian, none" -- "$F" render --pixel-filter tent
expect bad-taa 2 "--taa: 'maybe' is not one of auto, on, off" -- "$F" render --taa maybe
expect view-taa-needs-taa 2 '--view taa needs the TAA pass' -- "$F" render --mode svgf --taa off --view taa
expect view-taa-without-jitter 2 '--view taa needs the TAA pass' -- "$F" render --mode svgf --pixel-filter none --view taa
expect bad-number 2 "--spp: 'many' is not a whole number" -- "$F" render --spp many
expect zero-spp 2 "--spp: '0' is not a whole number in 1\.\.65536" -- "$F" render --spp 0
expect bad-size 2 "--size: '12by5' is not WxH" -- "$F" render --size 12by5
expect missing-arg 2 '--frames needs an argument' -- "$F" render --frames
expect wrong-command 2 '--out does not apply to .info.' -- "$F" info --out x.png
expect bad-extension 2 'must end in .png or .pfm' -- "$F" render --out x.jpg
expect bad-exposure 2 "--exposure: 'nan' is not a number in \[-64, 64\]" -- "$F" render --exposure nan
expect zero-arena 2 "--arena-mib: '0' is not a whole number in plan, or 1\.\." -- "$F" render --arena-mib 0
expect no-driver 6 'no Vulkan (driver|device) found' -- env VK_DRIVER_FILES=$T/none.json VK_ICD_FILENAMES= "$F" render --out "$T/x.png"
expect no-such-device 6 '--device 7: no such device' -- "$F" render --device 7 --out "$T/x.png"
expect no-such-device-name 6 '--device nvidia: no such device' -- "$F" render --device nvidia --out "$T/x.png"
expect devices 0 'llvmpipe.* pipeline, compute +compute' -- "$F" devices
expect arena-too-small 5 'driver heap refused [0-9]+ bytes.*raise --arena-mib' -- "$F" render --arena-mib 2 --size 64x48 --out "$T/x.png"
expect unwritable-output 9 "$T/no/such/dir/x.png" -- "$F" render --size 16x12 --spp 1 --bounces 1 --out "$T/no/such/dir/x.png"
expect over-budget 5 'over the budget of 1.00 MiB' -- "$F" render --budget-mib 1 --size 640x480 --out "$T/x.png"
expect render-png 0 '' -- "$F" render --validate --size 32x24 --spp 1 --bounces 2 --out "$T/a.png"
if [ -s "$T/a.png" ] && head -c 8 "$T/a.png" | od -c | grep -q 'P   N   G'; then
	pass=$((pass + 1)); echo "PASS png-written"
else
	fail=$((fail + 1)); echo "FAIL png-written"
fi
expect render-every-frame 0 '' -- "$F" render --size 16x12 --spp 1 --bounces 1 --frames 3 --out "$T/f%d.pfm"
if [ -s "$T/f0.pfm" ] && [ -s "$T/f2.pfm" ] && head -c 2 "$T/f1.pfm" | grep -q PF; then
	pass=$((pass + 1)); echo "PASS pfm-per-frame"
else
	fail=$((fail + 1)); echo "FAIL pfm-per-frame"
fi
expect bad-sigma 2 "--sigma-l: '0' is not a number in \(0, 1e\+06\]" -- "$F" render --sigma-l 0
# the edge-stopping options reach the filter: another sigma, another image
expect sigma-default 0 '' -- "$F" render --mode svgf --size 24x18 --spp 1 --bounces 2 --frames 3 --out "$T/s1.pfm"
expect sigma-wide 0 '' -- "$F" render --mode svgf --size 24x18 --spp 1 --bounces 2 --frames 3 --sigma-l 1000 --sigma-n 1 --out "$T/s2.pfm"
if ! cmp -s "$T/s1.pfm" "$T/s2.pfm"; then pass=$((pass + 1)); echo "PASS sigma-changes-the-filter"; else
	fail=$((fail + 1)); echo "FAIL sigma-changes-the-filter: same image with --sigma-l 1000 --sigma-n 1"; fi
expect info 0 'mirrors +yes' -- "$F" info
# --split-lighting: accepted in raw mode (no effect: the same bytes), two
# channels dumped in svgf mode, and a flag that takes no value
expect split-raw 0 '' -- "$F" render --size 16x12 --spp 1 --bounces 2 --split-lighting --out "$T/sr.pfm"
expect split-raw-ref 0 '' -- "$F" render --size 16x12 --spp 1 --bounces 2 --out "$T/sr0.pfm"
if cmp -s "$T/sr.pfm" "$T/sr0.pfm"; then pass=$((pass + 1)); echo "PASS split-raw-no-effect"; else
	fail=$((fail + 1)); echo "FAIL split-raw-no-effect: raw mode changed with --split-lighting"; fi
mkdir -p "$T/sd"
expect split-dump 0 '' -- "$F" render --size 16x12 --spp 1 --bounces 2 --nee --mode svgf --split-lighting --frames 2 \
	--dump "$T/sd" --out "$T/sd.png"
if [ -s "$T/sd/f0001_input_indirect.pfm" ] && [ -s "$T/sd/f0001_filtered_indirect.pfm" ] &&
	python3 -c "
import json; d = json.load(open('$T/sd/index.json'))
b = [e['buffer'] for e in d if e['frame'] == 1]
assert 'input_indirect' in b and 'moments_indirect' in b and 'colour_history_indirect' in b and 'output' in b, b
assert 'taa_history' in b and 'taa_clip' in b and 'taa_history_indirect' not in b, b
assert 'output_indirect' not in b and len(b) == 17, b" 2>"$T/err"
then pass=$((pass + 1)); echo "PASS split-dump-both-channels"; else
	fail=$((fail + 1)); echo "FAIL split-dump-both-channels"; head -c 600 "$T/err"; fi
expect split-takes-no-value 2 '--split-lighting takes no argument' -- "$F" render --split-lighting=yes
printf 'mode = svgf\nsplit_lighting = yes\nsize = 16x12\n' >"$T/split.conf"
expect split-from-board 0 'radiance indirect' -- "$F" memreport --board "$T/split.conf"
printf 'mode = svgf\nsplit_lighting = maybe\n' >"$T/split2.conf"
expect split-bad-board-value 3 "split2.conf:2: split_lighting: 'maybe' is not one of yes, no" -- "$F" memreport --board "$T/split2.conf"
finish render_cli
