#!/bin/sh
# soak.sh: memory stays flat in the kiosk loop: after frame 10 no arena
# allocation, no change in the driver heap's live allocations or bytes, no
# device allocation (faust run --soak; lavapipe's per-submit allocations
# are freed within the frame, which the heap's live count shows).
set -u
F=${O:-build/release}/faust
pass=0; fail=0
for mode in raw svgf; do
	out=$("$F" run --present headless --soak 300 --size 32x24 --spp 1 --bounces 2 --mode $mode 2>&1)
	rc=$?
	if [ $rc -eq 0 ] && echo "$out" | grep -q 'soak: flat'; then
		pass=$((pass + 1)); echo "PASS soak-$mode: $(echo "$out" | grep 'driver heap live' | tr -s ' ')"
	else
		fail=$((fail + 1)); echo "FAIL soak-$mode (exit $rc):"; echo "$out" | grep soak
	fi
done
echo "soak: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
