#!/bin/sh
# soak.sh: memory stays flat in the kiosk loop: after frame 10 no arena
# allocation, no change in the driver heap's live allocations or bytes, no
# device allocation (faust run --soak; lavapipe's per-submit allocations
# are freed within the frame, which the heap's live count shows).
set -u
. "$(dirname "$0")/../lib.sh"
for mode in raw svgf; do
	out=$("$F" run --present headless --soak 300 --size 32x24 --spp 1 --bounces 2 --mode $mode 2>&1)
	rc=$?
	if [ $rc -eq 0 ] && echo "$out" | grep -q 'soak: flat'; then
		ok "soak-$mode: $(echo "$out" | grep 'driver heap live' | tr -s ' ')"
	else
		bad "soak-$mode" "exit $rc"; echo "$out" | grep soak
	fi
done
finish soak
