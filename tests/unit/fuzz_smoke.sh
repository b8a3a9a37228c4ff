#!/bin/sh
# fuzz_smoke: builds the libFuzzer targets (make fuzz) and runs each for a
# few seconds over its seed corpus (tests/fuzz/corpus/<target>); a crash,
# leak of an OOB read, timeout or exit() fails it. Total well under 60 s.
# New inputs go to build/fuzz/corpus/<target>, crashes to build/fuzz/artifacts/.
set -u
secs=${FUZZ_SECS:-2}
if ! command -v clang >/dev/null 2>&1; then
	echo "SKIP: clang not installed"
	echo "fuzz_smoke: 0 passed, 0 failed, 1 skipped"
	exit 0
fi
if ! make -s fuzz >build/fuzz-build.log 2>&1; then
	mkdir -p build; cat build/fuzz-build.log
	echo "FAIL build"
	echo "fuzz_smoke: 0 passed, 1 failed"
	exit 1
fi
passed=0; failed=0
mkdir -p build/fuzz/artifacts
for t in scene off obj ply board; do
	mkdir -p "build/fuzz/corpus/$t"
	log=build/fuzz/fuzz_$t.log
	if build/fuzz/fuzz_$t -max_total_time="$secs" -timeout=5 -rss_limit_mb=2048 \
		-artifact_prefix=build/fuzz/artifacts/"$t"- \
		"build/fuzz/corpus/$t" "tests/fuzz/corpus/$t" >"$log" 2>&1; then
		echo "PASS fuzz_$t ($(sed -nE 's/^Done ([0-9]+) runs.*/\1/p' "$log") runs)"
		passed=$((passed + 1))
	else
		echo "FAIL fuzz_$t:"; grep -E 'ERROR|SUMMARY|Test unit written' "$log" | head -n 5
		failed=$((failed + 1))
	fi
done
echo "fuzz_smoke: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
