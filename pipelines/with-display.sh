#!/usr/bin/env bash
# Runs a command with a private Xvfb display, whose number the server picks itself (-displayfd), so
# that runs started at the same moment never race for one (xvfb-run -a does, and one of them then
# finds no X server). Debian's VTK renders only through an X server.
#   pipelines/with-display.sh hexflesh-report --work work/skin_block
set -euo pipefail
ready=$(mktemp)
Xvfb -displayfd 3 -screen 0 1600x1200x24 -nolisten tcp 3> "$ready" 2> /dev/null &
server=$!
trap 'kill "$server" 2> /dev/null || true; rm -f "$ready"' EXIT
for _ in $(seq 100); do
  [ -s "$ready" ] && break
  kill -0 "$server" 2> /dev/null || { echo "with-display.sh: Xvfb did not start" >&2; exit 1; }
  sleep 0.1
done
[ -s "$ready" ] || { echo "with-display.sh: Xvfb gave no display in 10 s" >&2; exit 1; }
DISPLAY=":$(head -1 "$ready")" "$@"
