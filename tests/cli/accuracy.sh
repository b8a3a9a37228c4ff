#!/bin/sh
# accuracy.sh: faust reference and faust accuracy end to end at 16x12: the
# reference's PFM and sidecar, the sweep's CSV (expected rows, finite
# values), JSON (json.tool), SVGs (minidom), the cached reference reused, a
# bad list refused with exit 2; the split-lighting dimension: svgf rows with
# split 0 and 1 (finite, labelled), raw rows only split 0; the pixel
# filter and TAA dimensions (rows, labels, the Markdown table's columns);
# the seeds: every row's mean inside its 95% interval, brightness and bias
# columns finite; the warning when no frame is left to time; --timing's
# rounds taken back with --times (GPU or, --cost cpu, CPU ms), a sweep's
# errors with --errors.
set -u
. "$(dirname "$0")/../lib.sh"

if "$F" reference --size 16x12 --spp 64 --bounces 4 --nee --out "$T/ref.pfm" 2>"$T/err" &&
	[ -s "$T/ref.pfm" ] && python3 -c "
import json,sys; d=json.load(open('$T/ref.pfm.json'))
assert d['spp']==64 and d['width']==16 and d['height']==12 and d['nee'] is True and d['bounces']==4, d" 2>>"$T/err"
then ok reference-pfm-and-sidecar; else bad_log reference-pfm-and-sidecar "$T/err"; fi

if "$F" accuracy --size 16x12 --spp 1 --bounces 4 --nee 0,1 --mode raw --frames 4 --seeds 3 --out "$T/sw" 2>"$T/err"; then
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
    for k in ('gpu_ms', 'rmse', 'relmse', 'ssim', 'brightness', 'bias_rmse', 'noise_rmse', 'tile_brightness_min'):
        assert math.isfinite(float(r[k])) and float(r[k]) >= 0, (k, r)
    # raw: one frame a seed, after the first seed's 3 warm-up frames
    assert r['seeds'] == '3' and int(r['timed_frames']) == 3, r
    assert float(r['gpu_ms_lo']) <= float(r['gpu_ms']) <= float(r['gpu_ms_hi']), r
    for k in ('rmse', 'relmse', 'ssim', 'ssim_tonemapped', 'brightness'):
        assert float(r[k + '_lo']) <= float(r[k]) <= float(r[k + '_hi']), (k, r)
    assert float(r['tile_brightness_min']) * 0.9999 <= float(r['brightness']) <= float(r['tile_brightness_max']) * 1.0001, r
# NEE at equal spp must be more accurate
by = {r['nee']: float(r['rmse']) for r in rows}
assert by['1'] < by['0'], by
PY
then ok csv-rows-finite; else bad_log csv-rows-finite "$T/err"; fi
if python3 -m json.tool "$T/sw/accuracy.json" >/dev/null 2>"$T/err"; then ok json-parses; else bad_log json-parses "$T/err"; fi
if python3 -c "import xml.dom.minidom as m; m.parse('$T/sw/accuracy.svg'); m.parse('$T/sw/recovery.svg')" 2>"$T/err"
then ok svg-parses; else bad_log svg-parses "$T/err"; fi
if [ -s "$T/sw/accuracy.md" ] && grep -q '| raw 1spp b4 nee |' "$T/sw/accuracy.md"; then ok md-table; else bad_log md-table "$T/err"; fi
if "$F" accuracy --size 16x12 --spp 1 --bounces 4 --nee 1 --mode svgf --frames 3 --seeds 2 --out "$T/sw" 2>"$T/err" &&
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
# the antialiasing dimensions: raw takes each filter once (no TAA), svgf
# each filter with TAA on and off, labelled and in the table's columns
if "$F" accuracy --size 16x12 --spp 1 --bounces 2 --nee 1 --mode raw,svgf --split-lighting 0 \
	--pixel-filter box,none --taa on,off --frames 3 --seeds 2 --out "$T/aa" 2>"$T/err" &&
	python3 - "$T/aa/accuracy.csv" "$T/aa/accuracy.md" <<'PY' 2>>"$T/err"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
got = sorted((r['mode'], r['pixel_filter'], r['taa']) for r in rows)
assert got == [('raw', 'box', 'off'), ('raw', 'none', 'off'), ('svgf', 'box', 'off'), ('svgf', 'box', 'on'),
               ('svgf', 'none', 'off'), ('svgf', 'none', 'on')], got
for r in rows:
    assert math.isfinite(float(r['gpu_ms'])) and math.isfinite(float(r['rmse'])), r
    assert r['label'].endswith(' none') == (r['pixel_filter'] == 'none') or 'noTAA' in r['label'], r['label']
    assert ('noTAA' in r['label']) == (r['mode'] == 'svgf' and r['taa'] == 'off'), r['label']
md = open(sys.argv[2]).read()
assert '| configuration | pixel filter | TAA |' in md and '| svgf 1spp b2 nee i5 t0 a0.2 none noTAA | none | off |' in md, md
PY
then ok aa-dimensions; else bad_log aa-dimensions "$T/err"; fi
expect frames-warning 0 'no timed frame after the 3 warm-up' -- \
	"$F" accuracy --size 16x12 --spp 1 --bounces 1 --nee 1 --mode temporal --split-lighting 0 --frames 1 --seeds 2 --out "$T/sw"
# timing apart (--timing, in rounds) and taken back (--times): the sweep's
# GPU ms and intervals are the timing run's, a grid it did not time or
# another size is refused (exit 3)
tg="--size 16x12 --spp 1 --bounces 1 --nee 1 --mode raw,temporal --split-lighting 0"
if "$F" accuracy $tg --frames 2 --rounds 3 --timing --out "$T/tm" 2>"$T/err" && [ ! -e "$T/tm/accuracy.csv" ] &&
	"$F" accuracy $tg --frames 3 --seeds 2 --ref "$T/sw/reference.pfm" --times "$T/tm/timing.json" --out "$T/tm" 2>>"$T/err" &&
	python3 - "$T/tm/timing.json" "$T/tm/accuracy.csv" <<'PY' 2>>"$T/err"
import csv, json, statistics, sys
t = {c['label']: c for c in json.load(open(sys.argv[1]))['configs']}
rows = list(csv.DictReader(open(sys.argv[2])))
assert sorted(t) == sorted(r['label'] for r in rows), (t.keys(), rows)
for r in rows:
    c = t[r['label']]
    assert len(c['round_ms']) == 3 and c['timed_frames'] == 6, c
    assert abs(c['gpu_ms'] - statistics.mean(c['round_ms'])) <= 1e-3 * c['gpu_ms'], c
    for k, v in (('gpu_ms', c['gpu_ms']), ('gpu_ms_lo', c['gpu_ms_ci95'][0]), ('gpu_ms_hi', c['gpu_ms_ci95'][1])):
        assert abs(float(r[k]) - v) <= 1e-3 * abs(v) + 1e-3, (k, r[k], v)
PY
then ok timing-rounds-taken-back; else bad_log timing-rounds-taken-back "$T/err"; fi
# the errors taken back (--errors, nothing rendered): the same table
cp "$T/tm/accuracy.json" "$T/tm/errors.json"
cp "$T/tm/accuracy.md" "$T/tm/first.md"
if "$F" accuracy $tg --frames 3 --seeds 2 --errors "$T/tm/errors.json" --times "$T/tm/timing.json" --out "$T/tm" 2>"$T/err" &&
	! grep -q reference "$T/err" && sed 1d "$T/tm/first.md" >"$T/a.md" && sed 1d "$T/tm/accuracy.md" >"$T/b.md" &&
	diff "$T/a.md" "$T/b.md" >"$T/diff" 2>&1; then
	ok errors-taken-back; else bad_log errors-taken-back "$T/diff"; fi
expect errors-other-seeds 3 '3 frames x 2 seeds, the sweep 3 x 4' -- \
	"$F" accuracy $tg --frames 3 --seeds 4 --errors "$T/tm/errors.json" --out "$T/tm"
# --cost cpu: the timing run's process CPU ms a frame instead of the GPU ms
if "$F" accuracy $tg --frames 3 --seeds 2 --errors "$T/tm/errors.json" --times "$T/tm/timing.json" --cost cpu \
	--out "$T/tm" 2>"$T/err" && python3 - "$T/tm/timing.json" "$T/tm/accuracy.csv" <<'PY' 2>>"$T/err"
import csv, json, sys
t = {c['label']: c for c in json.load(open(sys.argv[1]))['configs']}
for r in csv.DictReader(open(sys.argv[2])):
    c = t[r['label']]
    assert 'gpu_ms' not in r and len(c['round_cpu_ms']) == 3 and all(x > 0 for x in c['round_cpu_ms']), (r, c)
    assert abs(float(r['cpu_ms']) - c['cpu_ms']) <= 1e-3 * c['cpu_ms'] + 1e-3, (r, c)
    assert float(r['cpu_ms_lo']) <= float(r['cpu_ms']) <= float(r['cpu_ms_hi']), r
PY
then ok cost-cpu; else bad_log cost-cpu "$T/err"; fi
expect cost-cpu-needs-times 2 'time the grid with --timing' -- "$F" accuracy $tg --cost cpu --out "$T/tm"
expect times-other-grid 3 "no time for 'svgf" -- \
	"$F" accuracy $tg --mode svgf --frames 3 --seeds 2 --ref "$T/sw/reference.pfm" --times "$T/tm/timing.json" --out "$T/tm"
expect times-other-size 3 'the sweep is builtin:cornell at 32x24' -- \
	"$F" accuracy --size 32x24 --mode raw --frames 3 --seeds 2 --times "$T/tm/timing.json" --out "$T/tm2"
"$F" accuracy --size 16x12 --pixel-filter box,tent --out "$T/x" 2>"$T/err"; rc=$?
if [ "$rc" -eq 2 ] && grep -q "'tent' is not one of box, gaussian, none" "$T/err"; then ok bad-filter-refused; else bad_log bad-filter-refused "$T/err"; fi
"$F" accuracy --size 16x12 --mode svgf --split-lighting 0,2 --out "$T/x" 2>"$T/err"; rc=$?
if [ "$rc" -eq 2 ] && grep -q "split-lighting" "$T/err"; then ok bad-split-refused; else bad_log bad-split-refused "$T/err"; fi
"$F" accuracy --size 16x12 --mode nope --out "$T/x" 2>"$T/err"; rc=$?
if [ "$rc" -eq 2 ] && grep -q "not one of raw, temporal, svgf" "$T/err"; then ok bad-list-refused; else bad_log bad-list-refused "$T/err"; fi

finish accuracy_cli
