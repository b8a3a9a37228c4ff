#!/bin/sh
# inputs.sh: one exit-code rule for input files. A scene, a mesh or a board
# profile exits 3 whatever is wrong with it: missing, a directory,
# unreadable (run as nobody when root) or malformed, each with a
# "file: what" line. An arena too small for the driver exits 5 (was 6), a
# missing device 6. And at the command line: a top-down camera with the
# default up renders light (the fallback up), a fov too small for a pixel
# and motion that overflows where the run reaches it exit 3.
set -u
. "$(dirname "$0")/../lib.sh"
# absolute, and $T open to all: some runs are as nobody
F=$(cd "$(dirname "$F")" && pwd)/faust
chmod 755 "$T"
# a file this user cannot read: as root, run faust as nobody
if [ "$(id -u)" = 0 ]; then
	if command -v setpriv >/dev/null 2>&1; then AS="setpriv --reuid=65534 --regid=65534 --clear-groups"; else AS=""; fi
else
	AS="env"
fi

# >>the files
cp scenes/cornell.scene "$T/good.scene"
mkdir "$T/dir.scene" "$T/dir.obj" "$T/dir.conf"
printf 'material m diffuse 0.5 0.5 0.5\nmesh q quad\ninstance a q m wobble 3\n' >"$T/bad.scene"
printf 'v 0 0 0\nv 1 0 0\nf 1 2 9\n' >"$T/bad.obj"
printf 'size = 64x48\nspp = lots\n' >"$T/bad.conf"
cp "$T/good.scene" "$T/unread.scene"; cp tests/data/*.obj "$T/unread.obj" 2>/dev/null || printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >"$T/unread.obj"
cp board/pc-lavapipe/board.conf "$T/unread.conf"
chmod 000 "$T/unread.scene" "$T/unread.obj" "$T/unread.conf"
mesh_scene() { # kind: a scene whose one mesh is $T/<kind>.obj
	printf 'material m diffuse 0.5 0.5 0.5\nmesh q file %s\ninstance a q m\n' "$T/$1.obj" >"$T/mesh-$1.scene"
	echo "$T/mesh-$1.scene"
}

for kind in missing dir unread bad; do
	case $kind in
	missing) sp="$T/none.scene"; bp="$T/none.conf" ;;
	*) sp="$T/$kind.scene"; bp="$T/$kind.conf" ;;
	esac
	runner=""
	if [ $kind = unread ]; then
		if [ -z "$AS" ]; then
			for what in scene mesh board; do skip "$what-unread: running as root without setpriv"; done
			continue
		fi
		runner=$AS
	fi
	expect "scene-$kind-exit-3" 3 "^$sp(:[0-9]+)?: " -- $runner "$F" info --scene "$sp"
	expect "mesh-$kind-exit-3" 3 "$T/(mesh-)?$kind(\\.obj|\\.scene)(:[0-9]+)?: " -- $runner "$F" info --scene "$(mesh_scene $kind)"
	expect "board-$kind-exit-3" 3 "$bp(:[0-9]+)?: " -- $runner "$F" memreport --board "$bp"
done
# >>arena and device
for mib in 4 5 6; do
	expect "arena-$mib-exit-5" 5 'raise --arena-mib' -- "$F" render --arena-mib $mib --size 16x12 --out "$T/x.png"
done
expect device-exit-6 6 'no such device' -- "$F" render --device 9 --size 16x12 --out "$T/x.png"

# >>refused at the command line
B=$T/good.scene
sed 's/^camera .*/camera position 0 1.9 0 target 0 0 0 fov 60/' "$B" >"$T/top.scene"
"$F" render --scene "$T/top.scene" --size 24x18 --spp 2 --bounces 2 --out "$T/top.pfm" 2>"$T/err"; rc=$?
if [ $rc -eq 0 ] && python3 -c "
import array, sys
d = open(sys.argv[1], 'rb').read(); a = array.array('f'); a.frombytes(d[d.index(b'-1.0\n') + 5:])
assert sum(a) / len(a) > 0.01, sum(a) / len(a)" "$T/top.pfm" 2>>"$T/err"; then ok top-down-renders-light; else
	bad top-down-renders-light "exit $rc: $(cat "$T/err")"; fi
sed 's/fov 37/fov 0.00001/' "$B" >"$T/fov.scene"
expect tiny-fov-exit-3 3 'camera fov 1e-05 degrees over 18 rows' -- "$F" render --scene "$T/fov.scene" --size 24x18 --out "$T/x.png"
{ sed 's/^instance box .*/instance box box white translate 3e38 0.6 -0.3 scale 0.5/' "$B"; echo 'key box 0 0 0 0'; echo 'key box 1 3e38 0 0'; } >"$T/far.scene"
expect overflow-at-frame-60-exit-3 3 "instance 'box': its transform is not finite at time 2 s" -- \
	"$F" render --scene "$T/far.scene" --size 24x18 --spp 1 --bounces 1 --frames 61 --out "$T/x.png"
expect overflow-not-reached-exit-0 0 '' -- "$F" render --scene "$T/far.scene" --size 24x18 --spp 1 --bounces 1 --frames 2 --out "$T/x.png"

finish inputs
