#!/bin/sh
# test_faust.sh: faust itself on the virtual board, end to end.
#
# Boots QEMU (TCG) with faust, lavapipe and the DRM modules in the initramfs,
# runs `faust run --board qemu-x86_64 --present kms --fixed-time --frames N
# --hold`, takes a screendump while faust holds its last frame, and compares
# the screen with the same frame rendered offscreen on the host
# (tests/board/screen_compare: letterbox and nearest-neighbour scaling worked
# out independently, bars black, tolerance TOL per channel). Runs both
# buffer routes on virtio-gpu (import of the scanout dma-buf, and copy) and
# the copy route on bochs-drm (no PRIME), checks faust exits 0 on SIGTERM,
# waits for a display that is not connected at start (--wait-display) and
# survives a hot-unplug, and runs `faust selftest` in the guest.
# Prints "board_faust: N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
. tests/lib.sh
B=build/board
IMG=$B/faust-image
FRAMES=${FRAMES:-3}
TOL=${TOL:-2}
mkdir -p "$B"
[ -x "$F" ] || { bad "test_faust: $F missing (make)"; finish board_faust; }
cc -O2 -o "$B/screen_compare" tests/board/screen_compare.c $(pkg-config --cflags --libs libpng) ||
	{ bad "screen_compare builds"; finish board_faust; }
if ! tools/board-image --out "$IMG" "$F" >"$B/faust-image.log" 2>&1; then
	bad "board image"; tail -5 "$B/faust-image.log"; finish board_faust
fi

# the frame the board should show, rendered offscreen on the host
VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.json \
	"$F" render --board qemu-x86_64 --frames "$FRAMES" --out "$B/expected.png" ||
	{ bad "offscreen frame renders"; finish board_faust; }

# the guest: faust holds its last frame until SIGTERM; board-snap NAME takes
# the picture. One boot runs several cases (TCG boots and lavapipe's shader
# compilation are the slow part; the shader cache lives on in /tmp).
guest_case() { # snap-name extra-faust-options
	echo "faust run --board qemu-x86_64 --present kms --fixed-time --frames $FRAMES --hold $2 >/tmp/$1.log 2>&1 &
pid=\$!
n=0; until grep -q 'holding frame' /tmp/$1.log || ! kill -0 \$pid 2>/dev/null || [ \$n -gt 900 ]; do sleep 0.2; n=\$((n + 1)); done
board-snap $1
kill -TERM \$pid; wait \$pid; st=\$?
sed 's/^/[$1] /' /tmp/$1.log
echo \"FAUST_STATUS $1 \$st\"
"
}

check_case() { # dir snap-name expected-route
	dir=$1 name=$2 route=$3
	if grep -q "FAUST_STATUS $name 0" "$dir/serial.log"; then
		ok "$name: faust ran, held its frame and exited 0 on SIGTERM"
	else
		bad "$name: faust failed in the guest"; grep "^\[$name\]\|FAUST_STATUS $name" "$dir/serial.log" | tail -8 | sed 's/^/    /'
		return
	fi
	if grep "^\[$name\]" "$dir/serial.log" | grep -q "$route route"; then ok "$name: $route route"; else
		bad "$name: expected the $route route"; grep "^\[$name\].*present:" "$dir/serial.log" | sed 's/^/    /'; fi
	if "$B/screen_compare" "$dir/$name.ppm" "$B/expected.png" "$TOL" >"$dir/$name.cmp"; then
		ok "$name: screen shows the offscreen frame ($(sed 's/screen_compare: //' "$dir/$name.cmp"))"
	else
		bad "$name: screen differs"; sed 's/^/    /' "$dir/$name.cmp"
	fi
}

# boot 1, virtio-gpu: zero-copy import, the copy route, and the self-test
selftest=""
if "$F" help | grep -q selftest; then
	selftest="faust selftest --board qemu-x86_64 --size 32x24 >/tmp/selftest.log 2>&1; echo SELFTEST_STATUS \$?; cat /tmp/selftest.log"
fi
# lavapipe's shader cache goes from boot 1 to boot 2 on a small raw disk, as
# a board keeps it on its storage: under TCG the first frame's shader
# compilation takes about two minutes, and boot 1 has already shown it works
# from an empty cache.
disk=$B/shader-cache.disk
rm -f "$disk"; dd if=/dev/zero of="$disk" bs=1M count=0 seek=128 2>/dev/null
dir=$B/faust-virtio
tests/board/run-board --gpu virtio --image "$IMG" --dir "$dir" --timeout 900 --disk "$disk" \
	"export MESA_SHADER_CACHE_DIR=/tmp/cache
$(guest_case virtio-import "")
$(guest_case virtio-copy "--present-route copy")
$selftest
tar -cf /dev/vda -C /tmp cache; echo \"CACHE_SAVED \$? \$(du -sk /tmp/cache | cut -f1) KiB\"" >"$dir.out" 2>&1
check_case "$dir" virtio-import "import (zero-copy)"
check_case "$dir" virtio-copy copy
if [ -n "$selftest" ]; then
	if grep -q "SELFTEST_STATUS 0" "$dir/serial.log"; then
		ok "selftest passes in the guest ($(grep -o 'selftest: [0-9]* passed, [0-9]* failed' "$dir/serial.log"))"
	else
		bad "selftest in the guest"; grep -A30 SELFTEST_STATUS "$dir/serial.log" | head -20 | sed 's/^/    /'
	fi
else
	echo "SKIP: faust selftest: this faust has no selftest command"
fi

# Hot-unplug: the kernel forces the connector off (sysfs status "off": a
# disconnected display whose CRTC still scans out, so no flip fails) and
# back ("detect"); faust must notice, keep rendering, set the mode again
# and go on presenting, then exit 0 on SIGTERM.
hotplug_case='faust run --board qemu-x86_64 --present kms --fixed-time --stats-every 1 >/tmp/hotplug.log 2>&1 &
pid=$!
cs=$(ls /sys/class/drm/card0-*/status | head -n 1)
wait_log() { n=0; until grep -q "$1" /tmp/hotplug.log || ! kill -0 $pid 2>/dev/null || [ $n -gt 600 ]; do sleep 0.2; n=$((n + 1)); done; }
wait_log " presented"
echo off > $cs
wait_log "display disconnected"
sleep 2.5
echo detect > $cs
wait_log "display is back"
sleep 2
kill -TERM $pid; wait $pid; st=$?
sed "s/^/[hotplug] /" /tmp/hotplug.log
echo "FAUST_STATUS hotplug $st"'

# No display at boot: the connector is forced off before faust starts (as a
# monitor that is not plugged in yet); with --wait-display (the unit's)
# faust must wait, retrying, and present once the display is there.
wait_case='cs=$(ls /sys/class/drm/card0-*/status | head -n 1)
echo off > $cs
faust run --board qemu-x86_64 --present kms --fixed-time --stats-every 1 --wait-display >/tmp/wait.log 2>&1 &
pid=$!
wait_log() { n=0; until grep -q "$1" /tmp/wait.log || ! kill -0 $pid 2>/dev/null || [ $n -gt 600 ]; do sleep 0.2; n=$((n + 1)); done; }
wait_log "no display yet (try 2)"
echo detect > $cs
wait_log " presented"
kill -TERM $pid; wait $pid; st=$?
sed "s/^/[wait] /" /tmp/wait.log
echo "FAUST_STATUS wait $st"'

# boot 2, bochs-drm (-vga std): no PRIME, so the copy route by itself; then
# no display at start, then the hot-unplug
dir=$B/faust-bochs
tests/board/run-board --gpu std --image "$IMG" --dir "$dir" --timeout 900 --disk "$disk" "export MESA_SHADER_CACHE_DIR=/tmp/cache
tar -xf /dev/vda -C /tmp; echo \"CACHE_RESTORED \$?\"
$(guest_case bochs "")
$wait_case
$hotplug_case" >"$dir.out" 2>&1
check_case "$dir" bochs copy
echo "    shader cache: $(grep -h '^CACHE_' "$B/faust-virtio/serial.log" "$dir/serial.log" | tr '\n' ' ')"
wl=$(grep '^\[wait\]' "$dir/serial.log")
if grep -q "FAUST_STATUS wait 0" "$dir/serial.log" && echo "$wl" | grep -q "no display yet (try 1)" &&
	echo "$wl" | grep -q "no display yet (try 2)" && echo "$wl" | grep -q '^\[wait\] faust: run: .*present: kms' &&
	echo "$wl" | grep ' presented' | tail -n 1 | grep -qv ' 0 presented'; then
	ok "no display at boot: faust waited ($(echo "$wl" | grep -c 'no display yet') tries), then presented and exited 0"
else
	bad "no display at boot"; echo "$wl" | tail -12 | sed 's/^/    /'; grep "FAUST_STATUS wait" "$dir/serial.log" | sed 's/^/    /'
fi
hp=$(grep '^\[hotplug\]' "$dir/serial.log")
if grep -q "FAUST_STATUS hotplug 0" "$dir/serial.log" && echo "$hp" | grep -q "display disconnected, will retry" &&
	echo "$hp" | grep -q "display is back"; then
	ok "hot-unplug: faust saw the display go, kept running, saw it come back and exited 0"
else
	bad "hot-unplug"; echo "$hp" | tail -12 | sed 's/^/    /'; grep "FAUST_STATUS hotplug" "$dir/serial.log" | sed 's/^/    /'
fi
# presented frames: at the last line with the display lost, and at the end
lost_at=$(echo "$hp" | grep 'display lost' | tail -n 1 | sed -nE 's/.* ([0-9]+) presented.*/\1/p')
end_at=$(echo "$hp" | grep ' presented' | tail -n 1 | sed -nE 's/.* ([0-9]+) presented.*/\1/p')
if [ -n "$lost_at" ] && [ -n "$end_at" ] && [ "$end_at" -gt "$lost_at" ]; then
	ok "hot-unplug: presenting again after the display came back ($lost_at presented while lost, $end_at at the end)"
else
	bad "hot-unplug: no frames presented after the display came back (lost at '${lost_at:-?}', end '${end_at:-?}')"
fi

finish board_faust
