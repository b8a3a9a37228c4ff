#!/bin/sh
# teardown.sh: a failed init step cleans up after itself. Every init step
# (err_init_step, in order: gpu_create's, for run presentation's open, the
# renderer's init table, for run presentation's create) can be made to fail
# after it made its objects: FAUST_TEST_FAIL_INIT=N fails the Nth. Under
# --validate each run must exit with that step's code (6 for device
# selection, 7 for the display, 5 for the plan and memory steps, 4 for the
# other Vulkan ones), name the step, and the validation layer must report
# nothing, in particular no object left alive when the device and the
# instance are destroyed. N past the last step: the run succeeds, so the
# hook is what failed before. render sweeps every step; run (the kiosk,
# headless) the display, the renderer's last step and presentation's
# create, torn down in mirror order. Tiny: 16x12, 1 spp.
set -u
. "$(dirname "$0")/../lib.sh"
# name:code per step, in init order (src/gpu.c gpu_steps[], src/renderer.c init_steps[])
GPU="instance:4 device_selection:6 device:4"
RENDERER="plan:5 memory:5 acceleration_structures:4 commands:4 upload:4 descriptors:4 pipelines:4 svgf:4"
sweep() { # label, "name:code ...", step numbers to fail ("all"), command...
	label=$1 steps=$2 which=$3; shift 3
	n=0
	for step in $steps; do
		n=$((n + 1)); name=$(echo "${step%:*}" | tr _ ' '); code=${step#*:}
		case " $which " in *" all "* | *" $n "*) ;; *) continue ;; esac
		FAUST_TEST_FAIL_INIT=$n "$@" >"$T/out" 2>"$T/err"; rc=$?
		if [ $rc -eq "$code" ] && grep -q "init step $n ($name) failed" "$T/err" && ! grep -qi 'validation' "$T/err"; then
			ok "$label-step-$n-$(echo "$name" | tr ' ' _)"
		else
			bad "$label-step-$n" "exit $rc (want $code): $(grep -v '^$' "$T/err" | head -c 700)"
		fi
	done
	# past the last step: the run succeeds, so the hook is what failed above
	FAUST_TEST_FAIL_INIT=$((n + 1)) "$@" >"$T/out" 2>"$T/err"; rc=$?
	if [ $rc -eq 0 ] && ! grep -qi 'validation' "$T/err" && ! grep -q 'init step' "$T/err"; then
		ok "$label-no-failure-at-step-$((n + 1))"
	else
		bad "$label-no-failure" "exit $rc: $(head -c 400 "$T/err")"
	fi
}
sweep render "$GPU $RENDERER" all "$F" render --validate --mode svgf --size 16x12 --spp 1 --bounces 1 --out "$T/x.png"
sweep run "$GPU display:7 $RENDERER presentation:4" "4 12 13" \
	"$F" run --validate --present headless --mode svgf --size 16x12 --spp 1 --bounces 1 --frames 2
finish teardown
