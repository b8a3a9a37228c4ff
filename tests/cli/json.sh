#!/bin/sh
# json.sh: every JSON faust writes is valid, with hostile strings in it (a
# scene name with a backslash, a tab and a byte that is not UTF-8; a scene
# path with a double quote): bench --json, memreport
# --json, the reference sidecar, accuracy.json and the --dump index each
# parse with Python's json module and give the strings back escaped, not
# mangled. accuracy reads the sidecar strictly: a malformed one is named
# with file:line and the reference is rendered again, not reused.
set -u
. "$(dirname "$0")/../lib.sh"

S="$T/we\"ird.scene"
{ printf 'name "back\\slash\ttab\377"\n'; grep -v '^name' scenes/cornell.scene; } >"$S"
# what the name must read back as (the byte 0xff is not UTF-8: U+FFFD)
NAME="'back' + chr(92) + 'slash' + chr(9) + 'tab' + chr(0xfffd)"
Q=16x12
# parses FILE and checks PY (an expression over d) is true
check_json() { # name file expression [argv[2]]
	if python3 -c "
import json, sys
d = json.load(open(sys.argv[1], encoding='utf-8'))
assert $3, d
" "$2" "${4:-}" 2>"$T/py"; then ok "$1"; else bad "$1" "$(tail -n 2 "$T/py")"; fi
}

"$F" bench --scene "$S" --json --size $Q --spp 1 --bounces 1 --frames 2 --mode raw >"$T/bench.json" 2>"$T/err"
check_json bench-json "$T/bench.json" "d['scene'] == $NAME and d['modes'][0]['mode'] == 'raw'"
"$F" memreport --scene "$S" --json --size $Q >"$T/mr.json" 2>"$T/err"
check_json memreport-json "$T/mr.json" "d['scene'].startswith($NAME) and d['width'] == 16"
"$F" reference --scene "$S" --size $Q --spp 4 --bounces 2 --out "$T/ref.pfm" 2>"$T/err"
check_json reference-sidecar "$T/ref.pfm.json" "d['scene'] == sys.argv[2] and d['spp'] == 4" "$S"
mkdir -p "$T/dump"
"$F" render --scene "$S" --mode svgf --size $Q --spp 1 --bounces 1 --frames 2 --dump "$T/dump" --out "$T/d.png" 2>"$T/err"
# 2 frames x 13 buffers (TAA on by default: its history and clip among them)
check_json dump-index "$T/dump/index.json" "len(d) == 26 and d[0]['frame'] == 0 and d[-1]['frame'] == 1"

# a malformed sidecar in the accuracy directory: named, then ignored
mkdir -p "$T/sw"
"$F" reference --size 8x6 --spp 4 --bounces 4 --out "$T/sw/reference.pfm" 2>/dev/null
printf '{"scene": "builtin:cornell",\n "frame": 0,\n}\n' >"$T/sw/reference.pfm.json"
"$F" accuracy --size 8x6 --spp 1 --bounces 2 --nee 0 --mode raw --frames 2 --out "$T/sw" 2>"$T/err"; rc=$?
if [ $rc -eq 0 ] && grep -q "reference.pfm.json:3: a trailing comma" "$T/err" && grep -q 'rendering it again' "$T/err" &&
	! grep -q reusing "$T/err"; then ok malformed-sidecar-refused; else bad malformed-sidecar-refused "exit $rc: $(cat "$T/err")"; fi
check_json accuracy-json "$T/sw/accuracy.json" "len(d['configs']) == 1 and d['configs'][0]['mode'] == 'raw'"
check_json rewritten-sidecar "$T/sw/reference.pfm.json" "d['frame'] == 0 and d['spp'] == 1024"
# the sidecar this run wrote is reused next time
"$F" accuracy --size 8x6 --spp 1 --bounces 2 --nee 0 --mode raw --frames 2 --out "$T/sw" 2>"$T/err"
if grep -q reusing "$T/err"; then ok good-sidecar-reused; else bad good-sidecar-reused "$(cat "$T/err")"; fi

finish json
