#!/bin/sh
# lint_fails: `make lint` cannot pass by silence. A linter that is not
# installed stops it before anything runs, one that crashes (a signal) or
# exits with an error fails the file it was linting, and a warning fails
# it too. Uses stand-in linters (shell scripts) and one small file.
set -u
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
ok() { pass=$((pass + 1)); echo "PASS $1"; }
no() { fail=$((fail + 1)); echo "FAIL $1: $2"; }
printf '#!/bin/sh\nkill -SEGV $$\n' >"$T/tidy-crash"
printf '#!/bin/sh\necho "error: unable to load compilation database" >&2; exit 1\n' >"$T/tidy-error"
printf '#!/bin/sh\necho "src/clock.c:1:1: warning: something [x]"\n' >"$T/tidy-warn"
printf '#!/bin/sh\nexit 0\n' >"$T/tidy-clean"
chmod +x "$T"/tidy-*

make -s lint-tools CLANG_TIDY="$T/no-such-clang-tidy" >"$T/out" 2>&1; rc=$?
if [ $rc -ne 0 ] && grep -q "no-such-clang-tidy is not installed" "$T/out"; then ok missing-linter-fails; else
	no missing-linter-fails "exit $rc: $(cat "$T/out")"; fi
for kind in crash error warn; do
	rm -f build/tidy/clock.log
	make -s build/tidy/clock.log CLANG_TIDY="$T/tidy-$kind" >"$T/out" 2>&1; rc=$?
	if [ $rc -ne 0 ] && [ ! -e build/tidy/clock.log ]; then ok "tidy-$kind-fails"; else
		no "tidy-$kind-fails" "exit $rc: $(cat "$T/out")"; fi
done
rm -f build/tidy/clock.log
make -s build/tidy/clock.log CLANG_TIDY="$T/tidy-clean" >"$T/out" 2>&1; rc=$?
if [ $rc -eq 0 ]; then ok tidy-clean-passes; else no tidy-clean-passes "exit $rc: $(cat "$T/out")"; fi
rm -f build/tidy/clock.log
echo "lint_fails: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
