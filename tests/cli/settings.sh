#!/bin/sh
# settings.sh: the one settings table as the user meets it: board/README.md's
# key table is the one faust prints, an empty board.conf is exactly the
# documented defaults, a bad value gets the same message from a board and
# from the command line, help, --version and the manual page.
set -u
. "$(dirname "$0")/../lib.sh"

# board/README.md's table is current (make docs regenerates it)
sed -n '/<!-- settings table: begin -->/,/<!-- settings table: end -->/p' board/README.md | sed '1d;$d' >"$T/readme.md"
"$F" help --board-keys >"$T/table.md"
check readme-table-is-the-binarys diff -u "$T/readme.md" "$T/table.md"

# an empty board is exactly the defaults: `faust settings` over it, over no
# board, and the README's default column, key by key
: >"$T/empty.conf"
"$F" settings --board "$T/empty.conf" | sed -n 's/^\([a-z_]*\) = \(.*[^ ]\) *# .*/\1 \2/p' >"$T/empty.txt"
"$F" settings | sed -n 's/^\([a-z_]*\) = \(.*[^ ]\) *# .*/\1 \2/p' >"$T/plain.txt"
sed -n 's/^| `\([a-z_]*\)` | .* | `\([^`]*\)` | .*/\1 \2/p' "$T/readme.md" >"$T/documented.txt"
check empty-board-is-no-board diff -u "$T/plain.txt" "$T/empty.txt"
check empty-board-is-the-documented-defaults diff -u "$T/documented.txt" "$T/empty.txt"
n=$(wc -l <"$T/documented.txt")
others=$("$F" settings --board "$T/empty.conf" | grep -v '^#' | grep -vc '# default$')
if [ "$n" -ge 25 ] && [ "$others" = 0 ]; then ok "$n keys, all from the defaults"; else bad "$n keys documented, $others not defaults"; fi

# every value a profile gives is marked with its line; the output reads back as a profile
"$F" settings --board pc-lavapipe >"$T/pc.conf"
if grep -q '^mode = temporal .*# .*pc-lavapipe/board.conf:[0-9]' "$T/pc.conf" && grep -q '^history_tap = 0 .*# default' "$T/pc.conf"; then
	ok "settings names where each value came from"
else
	bad "settings origins"; head -20 "$T/pc.conf" | sed 's/^/    /'
fi
"$F" settings --board "$T/pc.conf" --spp 2 | sed 's/ *#.*//' >"$T/round.txt"
sed 's/ *#.*//; s/^spp = 1$/spp = 2/' "$T/pc.conf" >"$T/pc.txt"
check settings-output-is-a-board diff -u "$T/pc.txt" "$T/round.txt"

# the same bad value, the same message: "faust: --opt: BODY (see faust --help)"
# on the command line (exit 2), "FILE:LINE: key: BODY" from a board (exit 3)
same_message() { # key option value
	printf '# one line\n%s = %s\n' "$1" "$3" >"$T/bad.conf"
	"$F" run --board "$T/bad.conf" --present headless >/dev/null 2>"$T/board.err"; brc=$?
	"$F" run "$2" "$3" --present headless >/dev/null 2>"$T/cli.err"; crc=$?
	b=$(sed -n "s|^$T/bad.conf:2: $1: ||p" "$T/board.err")
	c=$(sed -n "s|^faust: $2: \(.*\) (see faust --help)$|\1|p" "$T/cli.err")
	if [ "$brc" = 3 ] && [ "$crc" = 2 ] && [ -n "$b" ] && [ "$b" = "$c" ]; then
		ok "$1 = $3: the same message ($b)"
	else
		bad "$1 = $3: board (exit $brc) '$(cat "$T/board.err")', command line (exit $crc) '$(cat "$T/cli.err")'"
	fi
}
same_message spp --spp 0
same_message iterations --iterations 9
same_message bounces --bounces 1000
same_message mode --mode fancy
same_message color_alpha --color-alpha 1.5
same_message display_mode --display-mode big
same_message size --size 0x10
same_message connector --connector 'a b'
# a history tap past the iterations: named by where it came from, never clamped
printf 'iterations = 3\nhistory_tap = 5\n' >"$T/tap.conf"
"$F" run --board "$T/tap.conf" >/dev/null 2>"$T/tap.err"; rc=$?
if [ "$rc" = 3 ] && grep -qx "$T/tap.conf:2: history_tap 5 must be at most iterations 3" "$T/tap.err"; then
	ok "board: history_tap past iterations"; else bad "board tap: exit $rc $(cat "$T/tap.err")"; fi
"$F" render --iterations 5 --history-tap 7 >/dev/null 2>"$T/tap.err"; rc=$?
if [ "$rc" = 2 ] && grep -qx "faust: --history-tap 7 must be at most --iterations 5 (see faust --help)" "$T/tap.err"; then
	ok "command line: --history-tap 7 with 5 iterations"; else bad "cli tap: exit $rc $(cat "$T/tap.err")"; fi
# --iterations auto (the default): a tap must name one of the fewest any device runs
"$F" render --history-tap 6 >/dev/null 2>"$T/tap.err"; rc=$?
if [ "$rc" = 2 ] && grep -qx "faust: --history-tap 6 must be at most --iterations auto (5 on CPUs, 5 on GPUs) (see faust --help)" "$T/tap.err"; then
	ok "command line: --history-tap 6 under --iterations auto"; else bad "cli tap auto: exit $rc $(cat "$T/tap.err")"; fi
printf 'iterations = auto\nhistory_tap = 2\n' >"$T/auto.conf"
if "$F" settings --board "$T/auto.conf" | grep -q '^iterations = auto .*auto.conf:1$' &&
	"$F" settings | grep -q '^iterations = auto .*# default$'; then
	ok "iterations = auto: a board's and the default"; else bad "iterations auto: $("$F" settings --board "$T/auto.conf" 2>&1 | grep iterations)"; fi
# a flag a board turned on, turned off on the command line
printf 'nee = yes\n' >"$T/nee.conf"
if "$F" settings --board "$T/nee.conf" --no-nee | grep -q '^nee = no .*# --nee'; then ok "--no-nee over a board"; else bad "--no-nee"; fi

# help, version, the manual page
check version sh -c "'$F' --version | grep -qx 'faust $(cat VERSION)\( (git [0-9a-f]*)\)\{0,1\}'"
check help-lists-commands sh -c "'$F' --help | grep -q '^  settings ' && '$F' -h | grep -q '^exit codes:'"
check help-command sh -c "'$F' help render | grep -q '^usage: faust render' && '$F' help render | grep -q -- '--spp N .*default 4'"
# run (the kiosk) takes the accuracy sweep's point, render the reference
# renderer's (raw, no NEE, 4 spp, 32 bounces): one table, two defaults
kiosk=$("$F" settings | sed -n 's/^\(spp\|bounces\|nee\|mode\) = \([^ ]*\) .*# default$/\1=\2/p' | tr '\n' ' ')
if "$F" help render | grep -q -- '--spp N .*default 4)' && "$F" help render | grep -q -- '--bounces N .*default 32)' &&
	"$F" help render | grep -q -- '--mode raw|temporal|svgf .*(default raw)' &&
	! "$F" help render | grep -q -- '--\[no-\]nee .*default on' &&
	[ "$kiosk" != "spp=4 bounces=32 nee=no mode=raw " ] &&
	"$F" help run | grep -q -- "--spp N .*default $(echo "$kiosk" | sed 's/.*spp=\([0-9]*\).*/\1/'))" &&
	"$F" help --man | grep -q 'for run, the kiosk'; then
	ok "run's defaults are the kiosk's ($kiosk), render's the reference renderer's"
else
	bad "kiosk defaults: run '$kiosk'"; "$F" help render | grep -E -- '--spp|--bounces|--mode|nee' | sed 's/^/    /'
fi
check help-command-is-its-help sh -c "'$F' help run >'$T/h1' && '$F' run --help >'$T/h2' && '$F' run -h >'$T/h3' && cmp '$T/h1' '$T/h2' && cmp '$T/h1' '$T/h3'"
"$F" help frobnicate >/dev/null 2>"$T/err"; rc=$?
if [ "$rc" = 2 ] && grep -q "unknown command 'frobnicate'" "$T/err"; then ok "help of an unknown command"; else bad "help frobnicate: $rc"; fi
"$F" help --man >"$T/faust.1"
if command -v groff >/dev/null; then
	groff -man -Tutf8 -ww -z "$T/faust.1" >"$T/groff.err" 2>&1
	if [ ! -s "$T/groff.err" ]; then ok "man page: groff warns of nothing"; else bad "man page warnings"; head "$T/groff.err"; fi
else
	skip "groff missing: the man page is not formatted"
fi
# every option and board key of the table is in the man page
missing=""
for o in $("$F" help --board-keys | sed -n 's/^| `\([a-z_]*\)` .*/\1/p') $(for c in render run bench memreport selftest; do "$F" help $c; done |
	sed -n 's/^  \(--[a-z][a-z-]*\).*/\1/p' | sort -u); do
	grep -q -- "$(printf '%s' "$o" | sed 's/-/\\\\-/g')" "$T/faust.1" || missing="$missing $o"
done
if [ -z "$missing" ]; then ok "man page has every option and key"; else bad "man page lacks:$missing"; fi

finish settings_cli
