#!/bin/sh
# accuracy.sh: faust reference and faust accuracy end to end at 16x12: the
# reference's PFM and sidecar, the sweep's CSV (expected rows, finite
# values), JSON (json.tool), SVGs (minidom), the cached reference reused, a
# bad list refused with exit 2; the split-lighting dimension: svgf rows with
# split 0 and 1 (finite, labelled), raw rows only split 0.
set -u
. "$(dirname "$0")/../lib.sh"

if "$F" reference --size 16x12 --spp 64 --bounces 4 --nee --out "$T/ref.pfm" 2>"$T/err" &&
	[ -s "$T/ref.pfm" ] && python3 -c "
import json,sys; d=json.load(open('$T/ref.pfm.json'))
assert d['spp']==64 and d['width']==16 and d['height']==12 and d['nee'] is True and d['bounces']==4, d" 2>>"$T/err"
then ok reference-pfm-and-sidecar; else bad_log reference-pfm-and-sidecar "$T/err"; fi

if "$F" accuracy --size 16x12 --spp 1 --bounces 4 --nee 0,1 --mode raw --frames 4 --out "$T/sw" 2>"$T/err"; then
	ok sweep-runs
else
	bad_log sweep-runs "$T/err"
fi
if python3 - "$T/sw/accuracy.csv" <<'PY' 2>"$T/err"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 2, rows
assert sorted(r['nee'] for r in rows) == ['0', '1']
assert all(r['split_lighting'] == '0' for r in rows), 'raw has nothing to split'
for r in rows:
    for k in ('gpu_ms', 'rmse', 'relmse', 'ssim'):
        assert math.isfinite(float(r[k])) and float(r[k]) >= 0, (k, r)
# NEE at equal spp must be more accurate
by = {r['nee']: float(r['rmse']) for r in rows}
assert by['1'] < by['0'], by
PY
then ok csv-rows-finite; else bad_log csv-rows-finite "$T/err"; fi
if python3 -m json.tool "$T/sw/accuracy.json" >/dev/null 2>"$T/err"; then ok json-parses; else bad_log json-parses "$T/err"; fi
if python3 -c "import xml.dom.minidom as m; m.parse('$T/sw/accuracy.svg'); m.parse('$T/sw/recovery.svg')" 2>"$T/err"
then ok svg-parses; else bad_log svg-parses "$T/err"; fi
if [ -s "$T/sw/accuracy.md" ] && grep -q '| raw 1spp b4 nee |' "$T/sw/accuracy.md"; then ok md-table; else bad_log md-table "$T/err"; fi
if "$F" accuracy --size 16x12 --spp 1 --bounces 4 --nee 1 --mode svgf --frames 3 --out "$T/sw" 2>"$T/err" &&
	grep -q 'reusing' "$T/err"; then ok reference-cached; else bad_log reference-cached "$T/err"; fi
if python3 - "$T/sw/accuracy.csv" "$T/sw/accuracy.json" <<'PY' 2>"$T/err"
import csv, json, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 2, rows
assert sorted(r['split_lighting'] for r in rows) == ['0', '1'], rows
for r in rows:
    for k in ('gpu_ms', 'rmse', 'relmse', 'ssim'):
        assert math.isfinite(float(r[k])) and float(r[k]) >= 0, (k, r)
    assert r['label'].endswith(' split') == (r['split_lighting'] == '1'), r['label']
d = json.load(open(sys.argv[2]))
assert sorted(c['split_lighting'] for c in d['configs']) == [False, True], d
PY
then ok split-rows-finite; else bad_log split-rows-finite "$T/err"; fi
"$F" accuracy --size 16x12 --mode svgf --split-lighting 0,2 --out "$T/x" 2>"$T/err"; rc=$?
if [ "$rc" -eq 2 ] && grep -q "split-lighting" "$T/err"; then ok bad-split-refused; else bad_log bad-split-refused "$T/err"; fi
"$F" accuracy --size 16x12 --mode nope --out "$T/x" 2>"$T/err"; rc=$?
if [ "$rc" -eq 2 ] && grep -q "not raw, temporal or svgf" "$T/err"; then ok bad-list-refused; else bad_log bad-list-refused "$T/err"; fi

finish accuracy_cli
