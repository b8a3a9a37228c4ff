#!/bin/sh
# install.sh: make install / uninstall / deb as a packager runs them: the
# installed faust finds its profiles beside itself whatever PREFIX was (no
# path compiled in: one binary for two prefixes), the unit passes
# `systemd-analyze verify` with the installed man page, uninstall leaves
# nothing, and the .deb holds the same files (lintian-clean where lintian is
# installed).
set -u
. "$(dirname "$0")/../lib.sh"
M="make --no-print-directory -s O=$O"

D=$T/root
check install-prefix-usr $M install DESTDIR="$D" PREFIX=/usr
for f in usr/bin/faust usr/share/man/man1/faust.1 usr/share/faust/board/pc-lavapipe/board.conf \
	usr/share/faust/board/qemu-x86_64/board.conf usr/share/faust/board/README.md lib/systemd/system/faust.service \
	lib/udev/rules.d/70-faust.rules; do
	[ -f "$D/$f" ] || bad "installed: $f missing"
done
grep -q '^ExecStart=/usr/bin/faust run --board ${FAUST_BOARD} --wait-display$' "$D/lib/systemd/system/faust.service" &&
	ok "unit: ExecStart under PREFIX" || bad "unit ExecStart"

# the installed binary, run from elsewhere (no ./board), no FAUST_BOARD_DIR
(cd "$T" && env -u FAUST_BOARD_DIR "$D/usr/bin/faust" settings --board pc-lavapipe) >"$T/settings" 2>&1
if grep -q "^mode = temporal .*# $D/usr/share/faust/board/pc-lavapipe/board.conf:" "$T/settings"; then
	ok "installed faust finds --board pc-lavapipe beside itself"
else
	bad "--board pc-lavapipe after install"; head -5 "$T/settings" | sed 's/^/    /'
fi
(cd "$T" && env -u FAUST_BOARD_DIR "$D/usr/bin/faust" render --board pc-lavapipe --size 16x12 --out "$T/pc.png") >"$T/render" 2>&1 &&
	[ -s "$T/pc.png" ] && ok "installed faust renders --board pc-lavapipe" ||
	{ bad "render --board pc-lavapipe"; tail -3 "$T/render" | sed 's/^/    /'; }

# another prefix: the same binary (nothing rebuilt, no path inside), its own profiles
D2=$T/root2
check install-prefix-opt $M install DESTDIR="$D2" PREFIX=/opt/faust
check one-binary-for-every-prefix cmp "$D/usr/bin/faust" "$D2/opt/faust/bin/faust"
(cd "$T" && env -u FAUST_BOARD_DIR "$D2/opt/faust/bin/faust" settings --board qemu-x86_64) 2>&1 |
	grep -q "# $D2/opt/faust/share/faust/board/qemu-x86_64/board.conf:" && ok "PREFIX=/opt/faust finds its own profiles" ||
	bad "PREFIX=/opt/faust profiles"

# the unit as systemd reads it: ExecStart and man:faust(1) must resolve, so
# point them at this DESTDIR; any message (even one systemd ignores) fails
if command -v systemd-analyze >/dev/null; then
	sed "s|/usr/bin/faust|$D/usr/bin/faust|" "$D/lib/systemd/system/faust.service" >"$T/faust.service"
	MANPATH=$D/usr/share/man systemd-analyze verify "$T/faust.service" >"$T/verify" 2>&1; rc=$?
	if [ "$rc" = 0 ] && [ ! -s "$T/verify" ]; then ok "systemd-analyze verify: clean"; else
		bad "systemd-analyze verify (exit $rc)"; sed 's/^/    /' "$T/verify"; fi
else
	skip "systemd-analyze missing (systemd): the unit is not verified"
fi

check uninstall $M uninstall DESTDIR="$D" PREFIX=/usr
left=$(find "$D" -type f | sed "s|^$D||")
[ -z "$left" ] && ok "uninstall leaves no file" || bad "uninstall left:$left"

# the package: the same layout (man page compressed), a control file with Depends
if command -v dpkg-deb >/dev/null && command -v dpkg-shlibdeps >/dev/null; then
	deb=$(tools/make-deb "$O" "$T/deb" 2>"$T/deb.err")
	if [ -f "$deb" ]; then
		dpkg-deb -c "$deb" | awk '{ print $6 }' >"$T/deb.list"
		miss=""
		for f in ./usr/bin/faust ./usr/share/man/man1/faust.1.gz ./usr/share/faust/board/pc-lavapipe/board.conf \
			./lib/systemd/system/faust.service ./lib/udev/rules.d/70-faust.rules ./usr/share/doc/faust-kiosk/copyright \
			./usr/share/doc/faust-kiosk/changelog.gz; do
			grep -qx -- "$f" "$T/deb.list" || miss="$miss $f"
		done
		dep=$(dpkg-deb -f "$deb" Depends)
		if [ -z "$miss" ] && echo "$dep" | grep -q 'libvulkan1' && echo "$dep" | grep -q 'libsystemd0'; then
			ok "deb: files and Depends ($dep)"
		else
			bad "deb: missing$miss; Depends: $dep"
		fi
		if command -v lintian >/dev/null; then
			lintian --tag-display-limit 0 "$deb" >"$T/lintian" 2>&1; rc=$?
			if [ "$rc" = 0 ] && ! grep -qE '^[EW]:' "$T/lintian"; then ok "lintian: no error or warning"; else
				bad "lintian (exit $rc)"; sed 's/^/    /' "$T/lintian" | head -20; fi
		else
			skip "lintian missing (tools/install-deps --board installs it): the package is not linted"
		fi
	else
		bad "make-deb"; sed 's/^/    /' "$T/deb.err"
	fi
else
	skip "dpkg-deb or dpkg-shlibdeps missing (dpkg-dev): no package built"
fi

finish install_cli
