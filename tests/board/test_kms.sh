#!/bin/sh
# test_kms.sh: the KMS backend (src/kms.c) end to end on the virtual
# board: QEMU with virtio-gpu, then with -vga std (bochs-drm).
#
# Builds tests/board/kms_pattern against src/kms.c, kms_select.c,
# arena.c, err.c, libdrm and libgbm, and the board image (tools/board-image),
# boots each GPU once and runs kms_pattern a few ways. Each run is checked:
#   - the screendump after the last flip equals the pattern of the last
#     frame exactly (frame f moves a marker box, so a stale buffer fails)
#   - every flip's event came (shown == frames)
#   - after kms_close the screen equals the one before kms_open (fbcon's
#     text; kms_pattern holds a second fd, so only kms_close can restore it)
#     and differs from the pattern
#   - the buffer type, PRIME and modeset path are the expected ones
# plus the error messages for a missing connector, an unoffered mode, and
# (on a host without /dev/dri) a missing DRM device.
# Prints "board_test: N passed, N failed". About 40 s; needs qemu-system-x86,
# busybox-static, cpio, kmod and apt access once (the kernel is cached in build/board).
set -u
cd "$(dirname "$0")/../.."
B=build/board
mkdir -p "$B"
. tests/lib.sh
# bad, then the last command's output (check_out and the cases write it to $B/last.out)
bad_out() { bad "$1"; [ -s "$B/last.out" ] && sed 's/^/    /' "$B/last.out"; return 0; }
# check_out NAME COMMAND...: the command's exit status decides
check_out() {
	n=$1; shift
	if "$@" > "$B/last.out" 2>&1; then ok "$n"; else bad_out "$n"; fi
}

command -v qemu-system-x86_64 >/dev/null || { skip "qemu-system-x86_64 missing (tools/install-deps --board)"; finish board_test; }
[ -x /bin/busybox ] || { skip "busybox-static missing (tools/install-deps --board)"; finish board_test; }

KP=$B/kms_pattern
# shellcheck disable=SC2046
if ! cc -std=c11 -D_DEFAULT_SOURCE -D_POSIX_C_SOURCE=200809L -Wall -Wextra -Werror -O2 -Isrc \
	$(pkg-config --cflags libdrm gbm) -o "$KP" tests/board/kms_pattern.c src/kms.c \
	src/kms_select.c src/arena.c src/err.c $(pkg-config --libs libdrm gbm) > "$B/last.out" 2>&1; then
	bad_out "build kms_pattern"; finish board_test
fi
ok "build kms_pattern"

# >>host: the message when there is no DRM device at all
if ! ls /dev/dri/card* >/dev/null 2>&1; then
	"$KP" --no-snap > "$B/last.out" 2>&1
	st=$?
	want="faust: no DRM device (/dev/dri/card* missing); use --present headless"
	if [ "$st" -eq 7 ] && grep -qxF "$want" "$B/last.out"; then ok "no /dev/dri: exit 7 and message"
	else echo "    status $st, want 7 and '$want'" >> "$B/last.out"; bad_out "no /dev/dri: exit 7 and message"; fi
fi

if ! tools/board-image "$KP" > "$B/last.out" 2>&1; then
	if grep -q 'apt-get download\|apt-cache knows no' "$B/last.out"; then
		skip "no kernel for the board: $(tail -n 1 "$B/last.out")"; finish board_test
	fi
	bad_out "tools/board-image"; finish board_test
fi
ok "tools/board-image"

ppm_size() { head -n 2 "$1" | tail -n 1; }
same_size() { [ "$(ppm_size "$1")" = "$(ppm_size "$2")" ] || { echo "    $1 is $(ppm_size "$1"), $2 is $(ppm_size "$2")"; return 1; }; }

# run_checks DIR TAG FRAMES WANT_DESC [size]: the checks of one kms_pattern run.
# "size": the restore is checked by the mode only (see the bochs case).
run_checks() {
	d=$1 t=$2 frames=$3 want=$4 restore=${5:-exact}
	line=$(grep "^kms_pattern $t: " "$d/serial.log" | head -n 1)
	if [ -z "$line" ]; then
		grep -v '^BOARD_SNAP' "$d/serial.log" > "$B/last.out"
		bad_out "$t: kms_pattern ran"; return
	fi
	desc=$(echo "$line" | sed 's/^kms_pattern [^:]*: \(.*\) frames .*/\1/')
	echo "     $t: $line"
	: > "$B/last.out"
	case "$desc" in
	*"$want"*) ok "$t: $want" ;;
	*) echo "    got '$desc'" > "$B/last.out"; bad_out "$t: $want" ;;
	esac
	shown=$(echo "$line" | sed -n 's/.* shown \([0-9]*\) .*/\1/p')
	if [ "$shown" = "$frames" ]; then ok "$t: $frames of $frames frames shown (flip events)"
	else echo "    shown '$shown'" > "$B/last.out"; bad_out "$t: $frames of $frames frames shown (flip events)"; fi
	size=$(echo "$desc" | awk '{ print $3 }' | sed 's/@.*//')
	w=${size%x*} h=${size#*x}
	"$KP" --expect "$w" "$h" $((frames - 1)) "$d/${t}expect.ppm"
	check_out "$t: screen equals frame $((frames - 1)) exactly ($size)" \
		"$KP" --compare "$d/${t}pattern.ppm" "$d/${t}expect.ppm" 0
	check_out "$t: before kms_open the screen shows fbcon's text" "$KP" --nonblack "$d/${t}before.ppm"
	if [ "$restore" = exact ]; then
		check_out "$t: after kms_close the screen is as before (restored)" \
			"$KP" --compare "$d/${t}restored.ppm" "$d/${t}before.ppm" 0
	else
		check_out "$t: after kms_close the mode is as before ($(ppm_size "$d/${t}before.ppm"))" \
			same_size "$d/${t}restored.ppm" "$d/${t}before.ppm"
	fi
	check_out "$t: after kms_close the pattern is gone" "$KP" --differ "$d/${t}restored.ppm" "$d/${t}pattern.ppm"
	case "$desc" in
	*prime*)
		grep -q "^kms_pattern $t: prime mmap ok" "$d/serial.log" &&
			ok "$t: the PRIME fd maps and shows the frame" || bad_out "$t: the PRIME fd maps and shows the frame" ;;
	esac
	grep -q "^kms_pattern $t: kms_check_display 0" "$d/serial.log" > "$B/last.out" 2>&1 &&
		ok "$t: kms_check_display says connected" || bad_out "$t: kms_check_display says connected"
}

fbcon='echo "faust board test: this is fbcon on tty1" > /dev/tty1'

# >>virtio-gpu, two heads (the second disconnected: auto must skip it):
# GBM (Mesa kms_swrast) + atomic + 2 buffers, then dumb + legacy + 3
d=$B/test-virtio
tests/board/run-board --gpu virtio2 --dir "$d" --timeout 90 "$fbcon
kms_pattern --no-snap --connector HDMI-A-9; echo \"NEG connector \$?\"
kms_pattern --no-snap --connector Virtual-2; echo \"NEG disconnected \$?\"
kms_pattern --no-snap --mode 123x45; echo \"NEG mode \$?\"
kms_pattern --tag a- --frames 8
FAUST_KMS_ALLOC=dumb FAUST_KMS_LEGACY=1 kms_pattern --tag b- --buffers 3 --frames 9" > "$B/last.out" 2>&1
st=$?
if [ "$st" -eq 0 ]; then ok "virtio-gpu: board booted, guest exit 0 ($(sed -n 's/.*, \([0-9]*\) s,.*/\1/p' "$B/last.out") s)"
else cat "$d/serial.log" >> "$B/last.out"; bad_out "virtio-gpu: board booted, guest exit 0 (status $st)"; fi
grep -q 'faust: connector HDMI-A-9 not found on /dev/dri/card0 (it has: Virtual-1, Virtual-2)' "$d/serial.log" &&
	grep -q 'NEG connector 7' "$d/serial.log" && ok "virtio-gpu: absent connector: exit 7 and message" ||
	{ grep -A1 'HDMI-A-9' "$d/serial.log" > "$B/last.out"; bad_out "virtio-gpu: absent connector: exit 7 and message"; }
grep -q 'faust: connector Virtual-2 on /dev/dri/card0 is disconnected; use --present headless' "$d/serial.log" &&
	grep -q 'NEG disconnected 7' "$d/serial.log" && ok "virtio-gpu: disconnected connector: exit 7 and message" ||
	{ grep -A1 'Virtual-2' "$d/serial.log" > "$B/last.out"; bad_out "virtio-gpu: disconnected connector: exit 7 and message"; }
grep -q 'faust: mode 123x45 not offered by Virtual-1 on /dev/dri/card0; it offers 1280x800@75 (preferred), ' "$d/serial.log" &&
	grep -q 'NEG mode 7' "$d/serial.log" && ok "virtio-gpu: unoffered mode: exit 7 and the list" ||
	{ grep -A1 '123x45' "$d/serial.log" > "$B/last.out"; bad_out "virtio-gpu: unoffered mode: exit 7 and the list"; }
# GBM in the guest needs Mesa's DRI loader (libgl1-mesa-dri); without it dumb buffers
if [ -f /usr/lib/x86_64-linux-gnu/dri/libdril_dri.so ]; then alloc=gbm
else alloc=dumb; echo "     no libgl1-mesa-dri: GBM falls back to dumb buffers"; fi
run_checks "$d" a- 8 "$alloc x2 prime atomic"
run_checks "$d" b- 9 "dumb x3 prime legacy"

# >>bochs-drm (-vga std): defaults, then dumb at another mode (restore must
# put fbcon's mode back too). bochs-drm's mode set does not pass
# VBE_DISPI_NOCLEARMEM, so QEMU clears the VRAM and fbcon's text with it:
# after a mode change only the restored mode can be compared.
d=$B/test-std
tests/board/run-board --gpu std --dir "$d" --timeout 90 "$fbcon
kms_pattern --tag a- --frames 8
FAUST_KMS_ALLOC=dumb kms_pattern --tag b- --mode 800x600 --frames 5" > "$B/last.out" 2>&1
st=$?
if [ "$st" -eq 0 ]; then ok "bochs-drm: board booted, guest exit 0 ($(sed -n 's/.*, \([0-9]*\) s,.*/\1/p' "$B/last.out") s)"
else cat "$d/serial.log" >> "$B/last.out"; bad_out "bochs-drm: board booted, guest exit 0 (status $st)"; fi
run_checks "$d" a- 8 "x2"
run_checks "$d" b- 5 "800x600@" size
finish board_test
