#!/bin/sh
# selftest: `faust selftest` from the command line, on lavapipe with
# validation on: exit 0, one PASS line per case, the summary, the time
# limit, valid JSON; and that every case can fail (FAUST_SELFTEST_BREAK
# perturbs its expected value: exit 1 and a FAIL line for that case only).
set -u
. "$(dirname "$0")/../lib.sh"
export VK_DRIVER_FILES=${VK_DRIVER_FILES:-/usr/share/vulkan/icd.d/lvp_icd.json}
export FAUST_VALIDATE=1
unset FAUST_SELFTEST_BREAK
CASES="closed-sphere cornell no-alloc-after-warmup memory"
LIMIT_S=15 # the boot-time budget on lavapipe, 2 cores

start=$(date +%s)
"$F" selftest >"$T/text" 2>"$T/err"; rc=$?
secs=$(( $(date +%s) - start ))
cat "$T/text"
check exit_0 [ "$rc" -eq 0 ]
check no_stderr [ ! -s "$T/err" ]
for c in $CASES; do
	check "line_$c" grep -Eq "^PASS $c: measured .+, expected .+ \(tolerance .+\), [0-9]+ ms$" "$T/text"
done
check one_line_per_case [ "$(grep -Ec '^(PASS|FAIL) ' "$T/text")" -eq 4 ]
check total_line grep -Eq '^total: [0-9.]+ s$' "$T/text"
check memory_line grep -Eq '^memory: permanent arena peak [0-9]+ / [0-9]+ B, frame arena peak .* driver heap peak [0-9]+ / [0-9]+ B \(live [0-9]+\), device plan [0-9]+ B' "$T/text"
check summary grep -q '^selftest: 4 passed, 0 failed$' "$T/text"
check "under_${LIMIT_S}s" [ "$secs" -le "$LIMIT_S" ]
echo "    wall time ${secs} s, $(grep '^total:' "$T/text")"

# JSON: valid, the same cases, all passing, with the memory numbers
"$F" selftest --json >"$T/st.json" 2>"$T/err"; rc=$?
check json_exit_0 [ "$rc" -eq 0 ]
check json_valid sh -c "python3 -m json.tool '$T/st.json' >/dev/null"
check json_content python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
names = [c["name"] for c in d["cases"]]
assert names == sys.argv[2].split(), names
assert all(c["pass"] for c in d["cases"]), d["cases"]
assert d["passed"] == 4 and d["failed"] == 0
m = d["memory"]
assert 0 < m["permanent_peak"] < m["permanent_cap"] and 0 < m["driver_heap_peak"] < m["driver_heap_cap"], m
assert m["device_plan_bytes"] > 0 and d["validation_errors"] == 0
' "$T/st.json" "$CASES"

# each case can fail: exit 1, FAIL for that case, PASS for the others
for c in $CASES; do
	FAUST_SELFTEST_BREAK=$c "$F" selftest >"$T/broken" 2>&1; rc=$?
	check "break_${c}_exit_1" [ "$rc" -eq 1 ]
	check "break_${c}_fail_line" sh -c "grep -q '^FAIL $c: measured' '$T/broken' &&
		[ \$(grep -c '^FAIL ' '$T/broken') -eq 1 ] && grep -q '^selftest: 3 passed, 1 failed$' '$T/broken'"
done
FAUST_SELFTEST_BREAK=no-such-case "$F" selftest >/dev/null 2>"$T/err"; rc=$?
check break_unknown_exit_2 sh -c "[ $rc -eq 2 ] && grep -q 'no-such-case: no such case' '$T/err'"

# a device budget smaller than the plan: the renders are refused, memory fails, exit 1
"$F" selftest --size 160x120 --budget-mib 1 >"$T/over" 2>"$T/err"; rc=$?
check budget_exit_1 [ "$rc" -eq 1 ]
check budget_memory_fails grep -q '^FAIL memory: .*device plan [0-9]* B, expected .*<= 1048576 B budget' "$T/over"

# options that do not apply are refused
"$F" selftest --out x.png >/dev/null 2>&1; rc=$?
check usage_exit_2 [ "$rc" -eq 2 ]

finish selftest_cli
