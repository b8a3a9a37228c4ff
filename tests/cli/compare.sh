#!/bin/sh
# compare.sh: `faust render --compare`: one image with a panel per mode, each
# panel exactly what `faust render --mode M` writes with the same settings,
# a label bar above, black gaps; bad lists refused with --mode's message.
set -u
. "$(dirname "$0")/../lib.sh"
A="--size 32x24 --spp 1 --bounces 2 --nee --frames 3"

"$F" render $A --compare raw,svgf --out "$T/cmp.pfm" 2>"$T/err" && "$F" render $A --mode raw --out "$T/raw.pfm" 2>>"$T/err" &&
	"$F" render $A --mode svgf --out "$T/svgf.pfm" 2>>"$T/err"
if [ $? != 0 ]; then bad "renders"; tail -5 "$T/err"; fi
if python3 - "$T" <<'EOF' >"$T/py" 2>&1; then ok "compare: $(cat "$T/py")"; else bad "compare panels"; sed 's/^/    /' "$T/py"; fi
import struct, sys
def pfm(path):
    with open(path, "rb") as f:
        assert f.readline().strip() == b"PF"
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        fmt = "<" if scale < 0 else ">"
        data = struct.unpack(fmt + "%df" % (w * h * 3), f.read(w * h * 12))
    rows = [data[(h - 1 - y) * w * 3:(h - y) * w * 3] for y in range(h)]  # top row first
    return w, h, rows
t = sys.argv[1]
cw, ch, c = pfm(t + "/cmp.pfm")
w, h, raw = pfm(t + "/raw.pfm")
_, _, svgf = pfm(t + "/svgf.pfm")
gap, bar = 2, 11  # scale 1 below 120 rows: a 2-pixel gap, a 7 + 4 row label bar
assert (cw, ch) == (2 * w + gap, h + bar), (cw, ch, w, h)
for i, ref in enumerate([raw, svgf]):
    x0 = i * (w + gap)
    for y in range(h):
        got = c[bar + y][x0 * 3:(x0 + w) * 3]
        assert got == ref[y], "panel %d row %d differs from the plain render" % (i, y)
assert raw != svgf, "raw and svgf panels are the same image"
ink = sum(1 for y in range(bar) for v in c[y][0:w * 3:3] if v == 1.0)
assert 20 <= ink <= 200, "label ink %d" % ink
assert all(v == 0.0 for y in range(ch) for v in c[y][w * 3:(w + gap) * 3]), "the gap is not black"
print("%dx%d, each panel bit-identical to render --mode, %d label pixels" % (cw, ch, ink))
EOF
"$F" render --compare raw,fancy --out "$T/x.png" >/dev/null 2>"$T/err"; rc=$?
if [ "$rc" = 2 ] && grep -q "^faust: --compare: 'fancy' is not one of raw, temporal, svgf$" "$T/err"; then ok "bad mode in the list"; else
	bad "bad list: exit $rc $(cat "$T/err")"; fi
"$F" render --compare raw --out "$T/f%d.png" >/dev/null 2>"$T/err"; rc=$?
[ "$rc" = 2 ] && ok "one image only" || bad "--compare with %d: exit $rc"
finish compare_cli
