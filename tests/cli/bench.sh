#!/bin/sh
# bench.sh: faust bench's alternating rounds, at 16x12: every mode runs
# --rounds blocks (its JSON lists each round's median frame time), the
# frame time is the median of those, raw's "vs raw" is exactly 1 and the
# others' lie within the range of their rounds' ratios, the rounds' mean
# has its Student-t interval; without raw there is no "vs raw" column (it
# printed "nanx"); fewer than 3 rounds is refused (exit 2).
set -u
. "$(dirname "$0")/../lib.sh"

if "$F" bench --size 16x12 --spp 1 --bounces 1 --frames 3 --rounds 3 --json >"$T/b.json" 2>"$T/err" &&
	python3 - "$T/b.json" <<'PY' 2>>"$T/err"
import json, statistics, sys
d = json.load(open(sys.argv[1]))
modes = {m['mode']: m for m in d['modes']}
assert sorted(modes) == ['raw', 'svgf', 'temporal'], modes.keys()
for m in d['modes']:
    r = m['round_frame_ms']
    assert len(r) == 3 and all(x > 0 for x in r), m
    assert m["frames"] == 3, m
    assert abs(m['frame_ms'] - statistics.median(r)) <= 1e-3 * m['frame_ms'] + 1e-4, (m['frame_ms'], r)
    assert m['vs_raw_lo'] <= m['vs_raw'] <= m['vs_raw_hi'], m
assert modes['raw']['vs_raw'] == 1 and modes['raw']['vs_raw_lo'] == 1, modes['raw']
for m in d['modes']:
    r = m['round_frame_ms']
    mean = sum(r) / 3
    lo, hi = m['round_mean_ms_ci95']
    # Student's t, 2 degrees of freedom: t(0.975, 2) = 4.303
    half = 4.303 * statistics.stdev(r) / 3 ** 0.5
    assert abs(m['round_mean_ms'] - mean) <= 1e-3 * mean + 1e-4, m
    # the JSON rounds to 1e-4 ms: each round +-5e-5 moves the stdev by at most
    # sqrt(3/2) 5e-5, the half-width by 4.303/sqrt(3) times that (1.52e-4), and
    # lo and hi add +-5e-5: 2.5e-4 in all (a quiet 16x12 run's spread is that small),
    # and the mean of the rounded rounds may sit 1e-4 outside the rounded lo, hi
    assert abs((hi - lo) / 2 - half) <= 1e-3 * half + 2.5e-4 and lo - 1e-4 <= mean <= hi + 1e-4, (m['round_frame_ms'], lo, hi, half)
PY
then ok rounds-in-json; else bad_log rounds-in-json "$T/err"; fi
# no raw entry: no "vs raw" column (it was "nanx")
if "$F" bench --size 16x12 --spp 1 --bounces 1 --frames 3 --mode svgf --atrous-kernel all >"$T/k.txt" 2>"$T/err" &&
	! grep -qi nan "$T/k.txt" && ! grep -q 'vs raw ' "$T/k.txt" && [ "$(grep -c '^  svgf .* compute ' "$T/k.txt")" = 3 ]; then
	ok no-raw-no-ratio; else bad_log no-raw-no-ratio "$T/k.txt"; fi
expect rounds-at-least-3 2 'rounds' -- "$F" bench --size 16x12 --frames 2 --rounds 2
finish bench_cli
