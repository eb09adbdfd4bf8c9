#!/usr/bin/env bash
# The web viewer's benchmark: serves web/ on 127.0.0.1 (web/build.sh must have written
# web/pkg/), loads `?bench` in headless Chromium in real time (the viewer runs the default
# scene at max speed and after 10 s logs `bench: <steps/s> steps/s, <fps> fps, …` to the
# console), prints that line and writes it to BENCH.txt when given (examples/viewer_fps
# --web-bench reads it). RUNS=N in the environment makes N runs, a browser and a line each.
# Fails if a run logs no line within 40 s, or runs below FLOOR steps/s (default 500, a floor
# for CI's noise; the goal, 2,000, is reported in docs/viewer-fps.md).
# Needs python3 and chromium.
# EMPTY=1 loads `?bench=empty` instead: an empty eframe window's frame rate, the ceiling of any
# egui app in this browser (no floor then; examples/viewer_fps --web-empty reads its lines).
# NO_WORKER=1 serves the site without worker.js (web/serve.sh): the viewer must then step in
# the page's own thread, which the line must say.
# Usage: [RUNS=N] [FLOOR=N] [EMPTY=1] [NO_WORKER=1] web/bench.sh [BENCH.txt]
set -euo pipefail
cd "$(dirname "$0")/.."
floor=${FLOOR:-500}
[ -f web/pkg/crumble_bg.wasm ] || { echo "error: web/pkg is missing: run web/build.sh first" >&2; exit 1; }
# shellcheck source=web/serve.sh
. web/serve.sh

# A remote-debugging port keeps headless Chromium running (no virtual time: the page's clock
# is the wall clock); it logs the page's console to stderr. Each run is a browser of its own.
runs=${RUNS:-1}
query=bench
if [ -n "${EMPTY:-}" ]; then query=bench=empty; floor=0; fi
lines=""
for run in $(seq "$runs"); do
  chromium --headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader \
    --user-data-dir="$work/profile-$run" --window-size=1280,800 --enable-logging=stderr --v=0 \
    --remote-debugging-port=0 "${url}?${query}" >/dev/null 2>"$work/browser.log" &
  browser=$!
  extra_pids="$extra_pids $browser"
  line=""
  for _ in $(seq 40); do
    line=$(grep -o 'bench: [0-9.]* steps/s, [0-9.]* fps[^"]*' "$work/browser.log" | head -n 1 || true)
    [ -n "$line" ] && break
    sleep 1
  done
  kill "$browser" 2>/dev/null || true
  wait "$browser" 2>/dev/null || true
  if [ -z "$line" ]; then
    echo "error: ?${query} logged no result within 40 s (run $run); chromium said:" >&2
    tail -n 20 "$work/browser.log" >&2
    exit 1
  fi
  echo "$line"
  lines="$lines$line"$'\n'
  if [ -n "${NO_WORKER:-}" ] && ! grep -q "stepped in the page's thread" <<<"$line"; then
    echo "error: without worker.js the viewer did not step in the page's thread" >&2
    exit 1
  fi
  steps=$(echo "$line" | awk '{ print int($2) }')
  if [ "$steps" -lt "$floor" ]; then
    echo "error: the web viewer ran $steps steps/s, below the floor of $floor" >&2
    exit 1
  fi
done
if [ -n "${1:-}" ]; then printf '%s' "$lines" >"$1"; fi
