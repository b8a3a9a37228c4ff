# lib.sh: the shell helpers every test script shares. Sourced, not run:
#   . "$(dirname "$0")/../lib.sh"      (tests/cli/*.sh, tests/board/*.sh)
#
# Sets F (the faust binary, $O/faust; O defaults to build/release), T (a
# temporary directory, removed at exit by lib_cleanup; a script that needs
# more cleanup sets its own EXIT trap and calls lib_cleanup from it) and the
# counters pass, fail and skip. Each result is one line that tests/run-all
# and a reader can grep: PASS NAME, FAIL NAME[: why], SKIP: why.
#   ok NAME                     a passed check
#   bad NAME [WHY]              a failed one, with why when given
#   bad_log NAME FILE           a failed one, then the first 600 bytes of FILE
#   check NAME COMMAND...       ok when COMMAND exits 0, else bad with the
#                               command and the first 1500 bytes of its output
#   expect NAME CODE PATTERN -- COMMAND...
#                               ok when COMMAND exits CODE and its stderr or
#                               stdout matches the ERE PATTERN (empty: any);
#                               else bad with the exit code and both outputs
#   skip WHY                    a check that cannot run here, and why
#   finish LABEL                prints "LABEL: N passed, N failed, N skipped"
#                               and exits 1 when any failed, else 0
O=${O:-build/release}
F=$O/faust
T=$(mktemp -d)
pass=0; fail=0; skip=0

lib_cleanup() { rm -rf "$T"; }
trap lib_cleanup EXIT

ok() { pass=$((pass + 1)); echo "PASS $1"; }
bad() {
	fail=$((fail + 1))
	if [ $# -gt 1 ]; then echo "FAIL $1: $2"; else echo "FAIL $1"; fi
}
bad_log() { bad "$1"; [ -f "$2" ] && head -c 600 "$2"; return 0; }
check() {
	name=$1; shift
	if "$@" >"$T/check.out" 2>&1; then ok "$name"; else
		bad "$name" "$*"; head -c 1500 "$T/check.out" | sed 's/^/    /'
	fi
}
expect() {
	name=$1 code=$2 pattern=$3; shift 4
	"$@" >"$T/out" 2>"$T/err"; rc=$?
	if [ "$rc" -eq "$code" ] && { [ -z "$pattern" ] || grep -qE -- "$pattern" "$T/err" "$T/out"; }; then
		ok "$name"
	else
		bad "$name" "exit $rc (want $code), output:"; head -c 600 "$T/err"; head -c 300 "$T/out"
	fi
}
skip() { skip=$((skip + 1)); echo "SKIP: $1"; }
finish() {
	echo "$1: $pass passed, $fail failed, $skip skipped"
	[ "$fail" -eq 0 ]
	exit $?
}
