#!/bin/sh
# memreport: `faust memreport` and `faust render --memory-report` from the
# command line, on lavapipe with validation on: JSON validity, exit codes
# (5 when over the budget), the --sizes table, the SVG, and that the report
# of the plan equals the report of what rendering allocated.
set -u
. "$(dirname "$0")/../lib.sh"
export VK_DRIVER_FILES=${VK_DRIVER_FILES:-/usr/share/vulkan/icd.d/lvp_icd.json}
export FAUST_VALIDATE=1

# text report: exit 0, the sections and the named format
"$F" memreport --size 320x240 >"$T/text" 2>"$T/err"; rc=$?
check text_exit_0 [ "$rc" -eq 0 ]
check text_has_sections sh -c "grep -q '^device memory by type' '$T/text' && grep -q '^resources' '$T/text' &&
	grep -q '^by pass' '$T/text' && grep -q '^host memory' '$T/text' && grep -q 'driver heap' '$T/text'"
check text_names_format grep -q 'radiance .*path tracer .*R32G32B32A32_SFLOAT .*320x240 .*1228800' "$T/text"
check text_budget_none grep -q '^budget: none' "$T/text"

# JSON: valid, and the radiance image is 320*240*16 bytes
"$F" memreport --size 320x240 --json >"$T/plan.json" 2>"$T/err"; rc=$?
check json_exit_0 [ "$rc" -eq 0 ]
check json_valid sh -c "python3 -m json.tool '$T/plan.json' >/dev/null"
check json_radiance python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
r = [x for x in d["resources"] if x["name"] == "radiance"][0]
assert r["bytes"] == 320 * 240 * 16 and r["format"] == "R32G32B32A32_SFLOAT", r
assert d["source"] == "plan" and d["budget"]["status"] == "none"
assert sum(t["block_bytes"] for t in d["memory_types"]) == d["totals"]["block_bytes"]
assert sum(p["bytes"] for p in d["passes"]) == d["totals"]["used_bytes"]
assert len(d["host"]["driver_heap"]["scopes"]) == 6
# plan as run: no readback buffers; the scaling at 320x240 and 640x480
assert not [x for x in d["resources"] if x["name"].startswith("readback")]
pp = d["per_pixel"]
assert abs(pp["fixed_bytes"] + 320 * 240 * pp["plan_bytes_per_pixel"] + pp["block_padding_bytes"] - d["totals"]["block_bytes"]) < 1
' "$T/plan.json"

# SVGF: per-frame images share memory (never live in one step), the G-buffer says why its formats
"$F" memreport --size 320x240 --mode svgf --gbuffer trace --json >"$T/svgf.json" 2>"$T/err"; rc=$?
check svgf_json_exit_0 [ "$rc" -eq 0 ]
check svgf_sharing python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
res = {x["name"]: x for x in d["resources"]}
steps = ["geometry", "upload", "tlas", "gbuffer", "gradproj", "trace", "gradient", "temporal", "variance", "a-trous", "remodulate", "taa", "resolve", "output"]
shared = [x for x in d["resources"] if x["shares_with"]]
assert len(shared) >= 3, shared
for x in shared:
    assert not x["across_frames"], x
    for o in x["shares_with"]:
        y = res[o]
        a = (steps.index(x["first_step"]), steps.index(x["last_step"]))
        b = (steps.index(y["first_step"]), steps.index(y["last_step"]))
        assert a[1] < b[0] or b[1] < a[0], (x["name"], y["name"])
t = d["totals"]
assert t["peak_bytes"] <= t["block_bytes"] < t["used_bytes"], t
assert res["G-buffer normal"]["format"] == "R16G16_SNORM" and res["G-buffer normal"]["format_why"]
assert res["radiance"]["last_step"] == "temporal"
# the plan B/px is that of the busiest step (to the rounding of the granularity), a step of a frame
pp = d["per_pixel"]
busiest = max(pp["steps"], key=pp["steps"].get)
assert abs(pp["steps"][busiest] - pp["plan_bytes_per_pixel"]) < 1.0, pp
assert busiest not in ("geometry", "upload"), pp
# the reservation sized from the measured peaks holds the peak of the permanent arena over its 7/16
h = d["host"]
assert h["permanent"]["peak"] * 16 / 7 < h["arena_mib_needed"] * 1048576 <= 2 * h["reservation"], h
' "$T/svgf.json"
# --arena-mib plan (the default): memreport's size is each part's need +
# 25% + 1 MiB (a page each); a render is fitted to its own, within that
# margin of memreport's (the render compiles pipelines, the plan does not)
"$F" render --size 320x240 --mode svgf --frames 2 --out "$T/box.png" --memory-report --json >"$T/run.json" 2>"$T/err"
check arena_from_the_plan python3 -c '
import json, sys
p = json.load(open(sys.argv[1]))["host"]; r = json.load(open(sys.argv[2]))["host"]
M, page = 1 << 20, 4096
n = p["need"]
want = sum(x + x // 100 * p["margin_pct"] + p["floor_mib"] * M for x in (n["permanent"], n["frame"], n["driver_heap"]))
assert p["margin_pct"] == 25 and p["floor_mib"] == 1, p
assert p["arena_mib"] == "plan" and not p["fitted"] and want <= p["plan_bytes"] < want + 3 * page, (want, p)
assert p["plan_mib"] == -(-p["plan_bytes"] // M), p
assert r["fitted"] and r["plan_bytes"] - 3 * page <= r["capacity"] <= r["plan_bytes"], r
assert p["plan_bytes"] / 1.25 <= r["capacity"] <= p["plan_bytes"] * 1.25, (p["plan_bytes"], r["capacity"])
assert 0 <= r["capacity"] - r["permanent"]["capacity"] - r["frame"]["capacity"] - r["driver_heap"]["capacity"] <= 256, r
assert r["permanent"]["peak"] <= r["permanent"]["capacity"] and r["driver_heap"]["failures"] == 0, r
' "$T/svgf.json" "$T/run.json"
check text_shows_sharing sh -c "'$F' memreport --size 320x240 --mode svgf | grep -q '^  plan peak' &&
	'$F' memreport --size 320x240 --mode svgf | grep -Eq 'radiance .*trace[.][.]temporal +#'"

# over the budget: OVER on stdout, the message on stderr, exit 5
"$F" memreport --size 320x240 --budget-mib 1 >"$T/over" 2>"$T/err"; rc=$?
check over_exit_5 [ "$rc" -eq 5 ]
check over_says_over grep -q '^budget: 1.00 MiB: OVER by' "$T/over"
check over_message grep -q 'OVER the budget of 1.00 MiB' "$T/err"
"$F" memreport --size 320x240 --budget-mib 1 --json >"$T/over.json" 2>/dev/null; rc=$?
check over_json_exit_5 [ "$rc" -eq 5 ]
check over_json_status python3 -c '
import json, sys
b = json.load(open(sys.argv[1]))["budget"]
assert b["status"] == "OVER" and b["over_by"] > 0, b
' "$T/over.json"
"$F" memreport --size 320x240 --budget-mib 64 >"$T/fits" 2>&1; rc=$?
check fits_exit_0 sh -c "[ $rc -eq 0 ] && grep -q '^budget: 64.00 MiB: OK' '$T/fits'"

# a speed trade (the CPU's geometry copy) only within the budget: the box's
# svgf plan at 320x240 is ~6.5 MiB with it, ~5.3 without (72 B/px)
"$F" memreport --size 320x240 --mode svgf --budget-mib 6 --json >"$T/trade.json" 2>"$T/err"; rc=$?
check trade_exit_0 [ "$rc" -eq 0 ]
check trade_dropped python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
geo = [x for x in d["resources"] if x["name"] == "SVGF geometry copy"]
if geo:  # CPUs plan it
    assert geo[0]["speed_trade"] and not geo[0]["planned"] and not geo[0]["shares_with"], geo
    assert d["budget"]["status"] == "OK" and abs(d["per_pixel"]["plan_bytes_per_pixel"] - 72) < 0.5, d["per_pixel"]
' "$T/trade.json"
"$F" memreport --size 320x240 --mode svgf >"$T/trade" 2>&1
check trade_planned_without_budget sh -c "! grep -q 'SVGF geometry copy' '$T/trade' ||
	grep -q '^  speed trade SVGF geometry copy  *planned' '$T/trade'"

# render refuses the same plan before allocating, exit 5
"$F" render --size 160x120 --budget-mib 1 --out "$T/x.png" >/dev/null 2>"$T/err"; rc=$?
check render_over_exit_5 [ "$rc" -eq 5 ]
check render_over_message grep -q 'over the budget of 1.00 MiB.*nothing was allocated' "$T/err"
check render_over_no_file [ ! -e "$T/x.png" ]

# --sizes: one row per size, and the largest that fits 32 MiB (1920x1080 needs ~40 MiB)
"$F" memreport --sizes 640x360,1280x720,1920x1080 --budget-mib 32 --svg "$T/bars.svg" >"$T/sizes" 2>/dev/null
check sizes_rows sh -c "grep -Eq '^  640x360 .* OK$' '$T/sizes' && grep -Eq '^  1280x720 .* OK$' '$T/sizes' &&
	grep -Eq '^  1920x1080 .* OVER$' '$T/sizes'"
check sizes_largest grep -q '^largest size that fits the budget: 1280x720' "$T/sizes"
check svg_well_formed python3 -c 'import xml.dom.minidom,sys; xml.dom.minidom.parse(sys.argv[1])' "$T/bars.svg"
check svg_has_bars python3 -c '
import xml.dom.minidom, sys
d = xml.dom.minidom.parse(sys.argv[1])
texts = [t.firstChild.data for t in d.getElementsByTagName("text") if t.firstChild]
for s in ("640x360", "1280x720", "1920x1080", "path tracer", "output", "geometry"):
    assert s in texts, (s, texts)
assert len(d.getElementsByTagName("rect")) > 3 * 4
' "$T/bars.svg"
# raw: radiance 16 and output 4 bytes a pixel; --readback adds the linear
# result 16 and the readback buffers 4 + 16 (render, selftest, ...)
for rb in "" --readback; do
	"$F" memreport --sizes 640x360,1280x720 --json $rb >"$T/sizes.json" 2>/dev/null
	check "sizes_json$rb" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
assert [(s["width"], s["height"]) for s in d["sizes"]] == [(640, 360), (1280, 720)]
assert d["largest_fitting"] == "1280x720"
a, b = d["sizes"]
assert b["used_bytes"] - a["used_bytes"] == (1280 * 720 - 640 * 360) * int(sys.argv[2]), b["used_bytes"] - a["used_bytes"]
' "$T/sizes.json" "$([ -n "$rb" ] && echo 56 || echo 20)"
done
"$F" memreport --sizes 640x --budget-mib 64 >/dev/null 2>&1; rc=$?
check sizes_bad_exit_2 [ "$rc" -eq 2 ]

# plan == allocation: the report after rendering matches the plan's, byte for byte
"$F" memreport --size 96x64 --json --readback >"$T/p.json" 2>/dev/null
"$F" render --size 96x64 --out "$T/r.png" --memory-report --json >"$T/a.json" 2>"$T/err"; rc=$?
check render_report_exit_0 [ "$rc" -eq 0 ]
check plan_equals_allocated python3 -c '
import json, sys
p = json.load(open(sys.argv[1])); a = json.load(open(sys.argv[2]))
assert p["source"] == "plan" and a["source"] == "allocated"
assert p["memory_types"] == a["memory_types"], (p["memory_types"], a["memory_types"])
assert p["resources"] == a["resources"]
assert p["totals"] == a["totals"]
' "$T/p.json" "$T/a.json"

finish memreport
