#!/bin/sh
# lag.sh: faust accuracy --lag end to end at 24x18 on scenes/light-off.scene
# with the light switched off at frame 4 instead of 24 (cheaper): with
# temporal gradients the whole image is under the threshold within 2
# frames of the change, plain svgf (alpha 0.2: 0.8^4 = 41% of the old
# light left) not within the 4 frames after it; both metrics (whole image,
# seen emitters masked) and their intervals finite. A second run without
# a change reuses the cached references, has the still run's level and
# the last frames' RMSE, and its per-frame RMSE is the first run's to the
# bit (the change only moves the summaries: one seed, one result).
set -u
. "$(dirname "$0")/../lib.sh"

sed 's/^emit light 0.78 0 0 0 step/emit light 0.12 0 0 0 step/' scenes/light-off.scene >"$T/off.scene"
lag() { "$F" accuracy --lag "$T/off.scene" --size 24x18 --spp 1 --bounces 2 --nee 1 --seeds 2 --frames 8 --out "$T/o" "$@"; }

if grep -q '^emit light 0.12' "$T/off.scene" && lag --lag-change 4 2>"$T/err" &&
	python3 - "$T/o/lag.json" <<'PY' 2>>"$T/err"
import json, math, sys
d = json.load(open(sys.argv[1]))
assert d['seeds'] == 2 and d['change'] == 4 and d['frames'] == 8, d
plain, grad = d['configs']
assert not plain['temporal_gradients'] and grad['temporal_gradients']
for c in d['configs']:
    for m in ('all', 'lit'):
        x = c[m]
        assert len(x['rmse_per_frame']) == 8 and all(math.isfinite(v) for v in x['rmse_per_frame']), x
        for k in ('rmse_from_change', 'static_rmse'):
            assert math.isfinite(x[k]['mean']) and math.isfinite(x[k]['half']), (k, x[k])
assert grad['all']['lag_frames'] is not None and grad['all']['lag_frames'] <= 2, grad['all']['lag_frames']
assert plain['all']['lag_frames'] is None, plain['all']['lag_frames']
PY
then ok light-off-lag; else bad_log light-off-lag "$T/err"; fi

cp "$T/o/lag.csv" "$T/first.csv" 2>/dev/null
if lag --lag-change 0 2>"$T/err" && grep -q 'reusing' "$T/err" && grep -q ' 0 references rendered' "$T/err"
then ok references-reused; else bad_log references-reused "$T/err"; fi
if python3 - "$T/o/lag.json" <<'PY' 2>"$T/err"
import json, math, sys
d = json.load(open(sys.argv[1]))
for c in d['configs']:
    for m in ('all', 'lit'):
        for k in ('rmse_after_warmup', 'rmse_last_frames', 'static_rmse'):
            assert math.isfinite(c[m][k]['mean']), (c['label'], m, k)
        assert 'lag_frames' not in c[m]
PY
then ok continuous-still-level; else bad_log continuous-still-level "$T/err"; fi
if cmp -s "$T/o/lag.csv" "$T/first.csv"; then ok same-seed-same-figures; else bad same-seed-same-figures; fi

finish lag
