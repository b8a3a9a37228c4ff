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
# and runs `faust selftest` in the guest when faust has it.
# Prints "board_faust: N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
O=${O:-build/release}
F=$O/faust
B=build/board
IMG=$B/faust-image
FRAMES=${FRAMES:-3}
TOL=${TOL:-2}
pass=0; fail=0
ok() { pass=$((pass + 1)); echo "PASS $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; }
mkdir -p "$B"
[ -x "$F" ] || { echo "test_faust: $F missing (make)"; echo "board_faust: 0 passed, 1 failed"; exit 1; }
cc -O2 -o "$B/screen_compare" tests/board/screen_compare.c $(pkg-config --cflags --libs libpng) ||
	{ echo "board_faust: 0 passed, 1 failed"; exit 1; }
if ! tools/board-image --out "$IMG" "$F" >"$B/faust-image.log" 2>&1; then
	echo "FAIL board image:"; tail -5 "$B/faust-image.log"; echo "board_faust: 0 passed, 1 failed"; exit 1
fi

# the frame the board should show, rendered offscreen on the host
VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.json \
	"$F" render --board qemu-x86_64 --frames "$FRAMES" --out "$B/expected.png" ||
	{ echo "board_faust: 0 passed, 1 failed"; exit 1; }

# the guest: faust holds its last frame until SIGTERM; board-snap takes the picture
guest_run() { # extra faust options
	echo "faust run --board qemu-x86_64 --present kms --fixed-time --frames $FRAMES --hold $1 >/tmp/log 2>&1 &
pid=\$!
n=0; until grep -q 'holding frame' /tmp/log || ! kill -0 \$pid 2>/dev/null || [ \$n -gt 900 ]; do sleep 0.2; n=\$((n + 1)); done
board-snap final
kill -TERM \$pid; wait \$pid; st=\$?
cat /tmp/log
echo FAUST_STATUS \$st
[ \$st -eq 0 ]"
}

run_case() { # name gpu options expected-route
	name=$1 gpu=$2 opts=$3 route=$4
	dir=$B/faust-$name
	if tests/board/run-board --gpu "$gpu" --image "$IMG" --dir "$dir" --timeout 240 "$(guest_run "$opts")" \
		>"$dir.out" 2>&1; then
		ok "$name: faust ran, held its frame and exited 0 on SIGTERM"
	else
		bad "$name: guest run failed"; tail -15 "$dir/serial.log" 2>/dev/null | sed 's/^/    /'
		return
	fi
	if grep -q "$route route" "$dir/serial.log"; then ok "$name: $route route"; else
		bad "$name: expected the $route route"; grep 'present:' "$dir/serial.log" | sed 's/^/    /'; fi
	if "$B/screen_compare" "$dir/final.ppm" "$B/expected.png" "$TOL" >"$dir.cmp"; then
		ok "$name: screen shows the offscreen frame ($(cat "$dir.cmp" | sed 's/screen_compare: //'))"
	else
		bad "$name: screen differs"; sed 's/^/    /' "$dir.cmp"
	fi
}

run_case virtio-import virtio "" "import (zero-copy)"
run_case virtio-copy virtio "--present-route copy" "copy"
run_case bochs-copy std "" "copy"

if "$F" help | grep -q selftest; then
	dir=$B/faust-selftest
	if tests/board/run-board --gpu virtio --image "$IMG" --dir "$dir" --timeout 240 \
		"faust selftest" >"$dir.out" 2>&1; then
		ok "selftest passes in the guest"
	else
		bad "selftest in the guest"; tail -20 "$dir/serial.log" | sed 's/^/    /'
	fi
else
	echo "SKIP: faust selftest: this faust has no selftest command yet"
fi
echo "board_faust: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
