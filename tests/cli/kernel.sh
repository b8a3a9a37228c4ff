#!/bin/sh
# kernel.sh: --atrous-kernel as the user meets it: bench runs every kernel
# side by side with the filter's cost per pass (at --iterations auto: 2 on
# lavapipe), accuracy sweeps it as a dimension with auto resolved to the
# device class's (lavapipe: 3x3-once),
# the board key sets it, and wrong uses exit 2 with one line. Two GPU runs:
# test_svgf_hard renders every kernel against its CPU reference.
set -u
. "$(dirname "$0")/../lib.sh"
R="--size 16x12 --frames 2 --spp 1 --bounces 1 --mode svgf"

printf 'name = t\natrous_kernel = 3x3\n' > "$T/board.conf"
expect board-key 0 '^atrous_kernel = 3x3 +# .*board.conf:2$' -- "$F" settings --board "$T/board.conf"
expect bad-value 2 "--atrous-kernel: '7x7' is not one of auto, 5x5, 3x3, 3x3-once, all" -- \
	"$F" render $R --atrous-kernel 7x7
expect all-only-in-bench 2 '^faust: --atrous-kernel all: only faust bench runs every kernel$' -- \
	"$F" render $R --atrous-kernel all
expect bench-all 0 '3x3-once vs 5x5 kernel, compute tracer, interleaved rounds: atrous [0-9.]+x, filter [0-9.]+x' -- \
	"$F" bench $R --atrous-kernel all
# each kernel's table has its a-trous pass
n=$(grep -cE '^  atrous +[0-9.]+' "$T/out")
if [ "$n" = 3 ]; then ok bench-atrous-rows; else bad bench-atrous-rows "$n a-trous rows, want 3"; fi
# --iterations auto (the default) is the device class's: 5 on lavapipe, every kernel
n=$(grep -c 'a-trous kernel, 5 iterations:' "$T/out")
if [ "$n" = 3 ]; then ok bench-iterations-auto; else bad bench-iterations-auto "$n tables at 5 iterations, want 3"; fi
expect accuracy-dimension 0 '' -- "$F" accuracy --size 16x12 --spp 1 --bounces 1 --nee 0 --mode svgf \
	--split-lighting 0 --atrous-kernel auto,5x5 --seeds 2 --frames 2 --ref-spp 64 --out "$T/acc"
if grep -q '"atrous_kernel": "3x3-once"' "$T/acc/accuracy.json" && grep -q '"atrous_kernel": "5x5"' "$T/acc/accuracy.json" &&
	grep -q '| svgf 1spp b1 i5 t0 a0.2 |' "$T/acc/accuracy.md" && grep -q '| svgf 1spp b1 i5 5x5 t0 a0.2 |' "$T/acc/accuracy.md"; then
	ok accuracy-kernel-column; else bad accuracy-kernel-column "$(head -c 400 "$T/acc/accuracy.md")"; fi
expect accuracy-bad-kernel 2 "--atrous-kernel: 'all' is not one of auto, 5x5, 3x3, 3x3-once" -- \
	"$F" accuracy --size 16x12 --mode svgf --atrous-kernel all --out "$T/acc2"
finish kernel_cli
