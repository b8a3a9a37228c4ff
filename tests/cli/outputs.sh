#!/bin/sh
# outputs.sh: no silent damage to output files, and signals.
#  - A full file system (a 256 KiB tmpfs mounted here and unmounted at the
#    end; SKIP where mounting is not allowed): every writer (PNG, PFM, SVG)
#    fails with exit 9, the old file is byte for byte what it was and no
#    temporary file is left in the directory.
#  - SIGTERM in the middle of a multi-frame render: exit 10, every file
#    written is complete (PNG ends in its IEND chunk, PFM has exactly
#    header + w*h*12 bytes), none is empty, no temporary file is left; a
#    single-file render stopped before its last frame leaves the old file.
#  - SIGINT likewise; `run` (the kiosk) exits 0 on SIGTERM and says so.
set -u
. "$(dirname "$0")/../lib.sh"
M=$T/full
mounted=0
cleanup() {
	[ "$mounted" = 1 ] && umount "$M"
	lib_cleanup
}
trap cleanup EXIT
# no .NAME.PID.N.tmp left in DIR
no_temp() { ! ls -A "$1" | grep -q '\.tmp$'; }
# png_complete FILE: non-empty and ends in the IEND chunk
png_complete() { [ -s "$1" ] && tail -c 8 "$1" | od -An -c | tr -d ' \n' | grep -q 'IEND'; }

# >>full file system
mkdir -p "$M"
if mount -t tmpfs -o size=256k tmpfs "$M" 2>"$T/mount.err"; then
	mounted=1
	"$F" render --size 16x12 --spp 1 --bounces 1 --out "$T/old.png" >/dev/null 2>&1
	"$F" render --size 16x12 --spp 1 --bounces 1 --out "$T/old.pfm" >/dev/null 2>&1
	printf '<svg>old</svg>\n' >"$T/old.svg"
	cp "$T/old.png" "$M/a.png"; cp "$T/old.pfm" "$M/a.pfm"; cp "$T/old.svg" "$M/a.svg"
	dd if=/dev/zero of="$M/fill" bs=4k 2>/dev/null # until ENOSPC
	for kind in png pfm; do
		"$F" render --size 256x192 --spp 1 --bounces 1 --out "$M/a.$kind" >"$T/out" 2>"$T/err"; rc=$?
		if [ $rc -eq 9 ] && grep -q "cannot write $M/a.$kind: No space left on device" "$T/err"; then
			ok "full-fs-$kind-exit-9"
		else
			bad "full-fs-$kind-exit-9" "exit $rc: $(cat "$T/err")"
		fi
		if cmp -s "$T/old.$kind" "$M/a.$kind"; then ok "full-fs-$kind-old-file-kept"; else
			bad "full-fs-$kind-old-file-kept" "$M/a.$kind changed"; fi
	done
	"$F" memreport --sizes 320x240,640x480 --svg "$M/a.svg" >/dev/null 2>"$T/err"; rc=$?
	if [ $rc -eq 9 ] && cmp -s "$T/old.svg" "$M/a.svg"; then ok full-fs-svg-old-file-kept; else
		bad full-fs-svg-old-file-kept "exit $rc: $(cat "$T/err")"; fi
	if no_temp "$M"; then ok full-fs-no-temporary-file; else
		bad full-fs-no-temporary-file "$(ls -A "$M")"; fi
	# with room again the same commands replace the file
	rm -f "$M/fill"
	"$F" render --size 16x12 --spp 1 --bounces 1 --seed 7 --out "$M/a.png" >/dev/null 2>&1; rc=$?
	if [ $rc -eq 0 ] && ! cmp -s "$T/old.png" "$M/a.png" && no_temp "$M"; then ok replaced-when-room; else
		bad replaced-when-room "exit $rc"; fi
else
	skip "full file system: cannot mount a tmpfs here ($(cat "$T/mount.err"))"
fi

# a link keeps pointing where it did; a directory is refused
mkdir -p "$T/l"; printf 'old\n' >"$T/l/real.png"; ln -s real.png "$T/l/link.png"
"$F" render --size 16x12 --spp 1 --bounces 1 --out "$T/l/link.png" >/dev/null 2>"$T/err"; rc=$?
if [ $rc -eq 0 ] && [ -L "$T/l/link.png" ] && png_complete "$T/l/real.png" && no_temp "$T/l"; then ok symlink-kept; else
	bad symlink-kept "exit $rc: $(ls -la "$T/l")"; fi
mkdir -p "$T/l/dir.png"
"$F" render --size 16x12 --spp 1 --bounces 1 --out "$T/l/dir.png" >/dev/null 2>"$T/err"; rc=$?
if [ $rc -eq 9 ] && grep -q "dir.png: Is a directory" "$T/err"; then ok directory-refused; else
	bad directory-refused "exit $rc: $(cat "$T/err")"; fi

# >>signals
# waits (up to 60 s) until FILE exists
wait_for() { i=0; while [ ! -e "$1" ] && [ $i -lt 600 ]; do sleep 0.1; i=$((i + 1)); done; }

stop_render() { # name signal pattern-extension
	name=$1 sig=$2 ext=$3
	D=$T/$name; mkdir -p "$D"
	"$F" render --size 48x36 --spp 2 --bounces 4 --frames 100000 --out "$D/f%d.$ext" >"$T/out" 2>"$T/err" &
	pid=$!
	wait_for "$D/f2.$ext"
	kill -"$sig" $pid; wait $pid; rc=$?
	if [ $rc -eq 10 ] && grep -q "stopped by SIG$sig after [0-9]* of 100000 frames; frames 0 to" "$T/err"; then
		ok "$name-exit-10"
	else
		bad "$name-exit-10" "exit $rc: $(cat "$T/err")"
	fi
	n=0; broken=""
	for f in "$D"/f*."$ext"; do
		n=$((n + 1))
		if [ "$ext" = png ]; then png_complete "$f" || broken="$broken $f"
		else [ "$(wc -c <"$f")" -eq $(($(printf 'PF\n48 36\n-1.0\n' | wc -c) + 48 * 36 * 12)) ] || broken="$broken $f"; fi
	done
	if [ -z "$broken" ] && [ $n -ge 3 ] && no_temp "$D"; then ok "$name-files-complete ($n files)"; else
		bad "$name-files-complete" "$n files, broken:$broken, $(ls -A "$D" | grep tmp)"; fi
}
stop_render sigterm-png TERM png
stop_render sigint-pfm INT pfm

# one output: stopped before the last frame, the old file stays
D=$T/single; mkdir -p "$D"; printf 'old\n' >"$D/x.png"
"$F" render --size 48x36 --spp 2 --bounces 4 --frames 100000 --out "$D/x.png" >"$T/out" 2>"$T/err" &
pid=$!
sleep 3; kill -TERM $pid; wait $pid; rc=$?
if [ $rc -eq 10 ] && [ "$(cat "$D/x.png")" = old ] && no_temp "$D" && grep -q "x.png not written" "$T/err"; then
	ok single-output-kept
else
	bad single-output-kept "exit $rc, $(cat "$T/err")"
fi

# the kiosk: a signal is how it stops (exit 0)
"$F" run --present headless --size 32x24 --spp 1 --bounces 1 >"$T/out" 2>"$T/err" &
pid=$!
sleep 3; kill -TERM $pid; wait $pid; rc=$?
if [ $rc -eq 0 ] && grep -q 'stopped by SIGTERM after [0-9]* frames' "$T/err"; then ok run-sigterm-exit-0; else
	bad run-sigterm-exit-0 "exit $rc: $(cat "$T/err")"; fi

finish outputs
