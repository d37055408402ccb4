#!/usr/bin/env bash
# Runs a command with a private Xvfb display, whose number the server picks itself (-displayfd), so
# that runs started at the same moment never race for one (xvfb-run -a does, and one of them then
# finds no X server). Debian's VTK renders only through an X server.
#   pipelines/with-display.sh hexflesh-report --work work/skin_block
#
# -noreset: by default an X server resets itself whenever its last client disconnects, and drops the
# connections that arrive during the reset. VTK connects once per render window and the report checks
# the display first, so about 2% of its connections were refused and VTK aborted with "bad X server
# connection. DISPLAY=:0" (tests/report: PrivateDisplay.TakesEveryConnectionOfAProcessThatReconnects).
set -euo pipefail
ready=$(mktemp)
Xvfb -displayfd 3 -screen 0 1600x1200x24 -nolisten tcp -noreset 3> "$ready" 2> /dev/null &
server=$!
stop() {
  kill "$server" 2> /dev/null || true
  wait "$server" 2> /dev/null || true
  rm -f "$ready"
}
trap stop EXIT
for _ in $(seq 100); do
  [ -s "$ready" ] && break
  kill -0 "$server" 2> /dev/null || { echo "with-display.sh: Xvfb did not start" >&2; exit 1; }
  sleep 0.1
done
[ -s "$ready" ] || { echo "with-display.sh: Xvfb gave no display in 10 s" >&2; exit 1; }
DISPLAY=":$(head -1 "$ready")" "$@"
