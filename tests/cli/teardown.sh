#!/bin/sh
# teardown.sh: a failed init step cleans up after itself. For every step N
# of the renderer's init table, FAUST_TEST_FAIL_INIT=N makes step N fail
# after it made its objects; under --validate each run must exit with that
# step's code (5 for the plan and memory steps, 4 for the Vulkan ones), name
# the step, and the validation layer must report nothing, in particular no
# object left alive when the device is destroyed. Then the kiosk (run,
# headless, presentation made after the renderer) fails its last step and
# runs to the end, both torn down in mirror order. Tiny: 16x12, 1 spp.
set -u
. "$(dirname "$0")/../lib.sh"
# the table in src/renderer.c (init_steps[]): name and exit code per step
STEPS="plan:5 memory:5 acceleration_structures:4 commands:4 upload:4 descriptors:4 pipelines:4 svgf:4"
sweep() { # label, steps, command...
	label=$1 steps=$2; shift 2
	n=0
	for step in $STEPS; do
		n=$((n + 1)); name=$(echo "${step%:*}" | tr _ ' '); code=${step#*:}
		case " $steps " in *" $n "*) ;; *) continue ;; esac
		FAUST_TEST_FAIL_INIT=$n "$@" >"$T/out" 2>"$T/err"; rc=$?
		if [ $rc -eq "$code" ] && grep -q "init step $n ($name) failed" "$T/err" && ! grep -qi 'validation' "$T/err"; then
			ok "$label-step-$n-$(echo "$name" | tr ' ' _)"
		else
			bad "$label-step-$n" "exit $rc (want $code): $(grep -v '^$' "$T/err" | head -c 700)"
		fi
	done
	# past the table: the run succeeds, so the hook is what failed above
	FAUST_TEST_FAIL_INIT=9 "$@" >"$T/out" 2>"$T/err"; rc=$?
	if [ $rc -eq 0 ] && ! grep -qi 'validation' "$T/err"; then ok "$label-no-failure"; else
		bad "$label-no-failure" "exit $rc: $(head -c 400 "$T/err")"; fi
}
sweep render "1 2 3 4 5 6 7 8" "$F" render --validate --mode svgf --size 16x12 --spp 1 --bounces 1 --out "$T/x.png"
sweep run "8" "$F" run --validate --present headless --mode svgf --size 16x12 --spp 1 --bounces 1 --frames 2
finish teardown
