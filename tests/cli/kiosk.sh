#!/bin/sh
# kiosk.sh: the kiosk's service behaviour on the host: --wait-display keeps
# trying with a growing, bounded delay and stops cleanly on SIGTERM; SIGHUP
# reads the board again and restarts in the same process (a profile that does
# not parse is logged and the running one kept); sd_notify readiness and
# watchdog pings reach $NOTIFY_SOCKET.
set -u
. "$(dirname "$0")/../lib.sh"
# wait_for FILE PATTERN [COUNT]: until FILE holds COUNT lines matching (60 s at most)
wait_for() {
	n=0
	until [ "$(grep -c -- "$2" "$1" 2>/dev/null)" -ge "${3:-1}" ] || [ $n -ge 600 ]; do sleep 0.1; n=$((n + 1)); done
	[ $n -lt 600 ]
}

# >>wait: no display here (no /dev/dri, or nothing connected): faust waits
if [ ! -e /dev/dri/card0 ]; then
	"$F" run --wait-display --present kms >"$T/wait.log" 2>&1 &
	pid=$!
	wait_for "$T/wait.log" 'no display yet (try 3)'
	kill -TERM $pid
	wait $pid; rc=$?
	if [ "$rc" = 0 ] && grep -q 'no display yet (try 1); trying again in 0.5 s' "$T/wait.log" &&
		grep -q 'no display yet (try 2); trying again in 1.0 s' "$T/wait.log" &&
		grep -q 'no display yet (try 3); trying again in 2.0 s' "$T/wait.log"; then
		ok "--wait-display: retries at 0.5, 1, 2 s, exit 0 on SIGTERM"
	else
		bad "--wait-display (exit $rc)"; sed 's/^/    /' "$T/wait.log" | tail -8
	fi
	"$F" run --present kms >/dev/null 2>&1; rc=$?
	if [ "$rc" = 7 ]; then ok "without --wait-display: exit 7 at once"; else bad "no display, no wait: exit $rc"; fi
else
	skip "this machine has a DRM card: the no-display wait is tested on the virtual board"
fi

# >>reload: SIGHUP with a changed profile, then with a broken one
printf 'size = 16x12\nspp = 1\nbounces = 1\nmode = svgf\npresent = headless\n' >"$T/b.conf"
"$F" run --board "$T/b.conf" >"$T/hup.log" 2>&1 &
pid=$!
wait_for "$T/hup.log" '^faust: run: .* 1 spp'
sed -i 's/^spp = 1$/spp = 2/' "$T/b.conf"
kill -HUP $pid
wait_for "$T/hup.log" '^faust: run: .* 2 spp'
echo 'spp = lots' >>"$T/b.conf"
kill -HUP $pid
wait_for "$T/hup.log" 'the running one stays'
sleep 0.5
kill -TERM $pid
wait $pid; rc=$?
if [ "$rc" = 0 ] && grep -q 'restarting with the profile read again (SIGHUP)' "$T/hup.log" &&
	grep -q "^faust: run: .* 2 spp" "$T/hup.log" && grep -q "b.conf:6: duplicate key 'spp'" "$T/hup.log" &&
	[ "$(grep -c "^faust: run:" "$T/hup.log")" = 2 ]; then
	ok "SIGHUP: the new profile runs in the same process; a broken one is refused and the old one kept"
else
	bad "SIGHUP reload (exit $rc)"; sed 's/^/    /' "$T/hup.log" | grep -v 'frames,' | tail -10
fi

# >>sd_notify: a datagram socket as systemd's; READY=1 after the first frame, then WATCHDOG=1
if command -v python3 >/dev/null; then
	python3 - "$F" "$T" <<'EOF' >"$T/notify.out" 2>&1
import os, socket, subprocess, sys, time
faust, tmp = sys.argv[1], sys.argv[2]
path = os.path.join(tmp, "notify.sock")
s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
s.bind(path)
s.settimeout(0.5)
env = dict(os.environ, NOTIFY_SOCKET=path, WATCHDOG_USEC="400000")
env.pop("WATCHDOG_PID", None)
p = subprocess.Popen([faust, "run", "--present", "headless", "--size", "16x12", "--spp", "1", "--bounces", "1",
                      "--duration", "3"], env=env, stderr=subprocess.DEVNULL)
got = []
end = time.time() + 60
while time.time() < end:
    try:
        got.append(s.recv(4096).decode())
    except socket.timeout:
        if p.poll() is not None:
            break
p.wait()
ready = [m for m in got if "READY=1" in m]
dog = [m for m in got if m == "WATCHDOG=1"]
stop = [m for m in got if "STOPPING=1" in m]
print("messages:", len(got), "ready:", ready[:1], "watchdog:", len(dog), "stopping:", len(stop), "exit:", p.returncode)
# 3 s with a 0.4 s watchdog pinged every quarter: about 30 pings
assert p.returncode == 0 and ready and "STATUS=presenting" in ready[0] and len(dog) >= 10 and stop, got[:5]
EOF
	if [ $? = 0 ]; then ok "sd_notify: $(cat "$T/notify.out")"; else bad "sd_notify"; sed 's/^/    /' "$T/notify.out" | tail -5; fi
else
	skip "python3 missing: sd_notify not checked"
fi

finish kiosk_cli
