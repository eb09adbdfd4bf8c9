#!/usr/bin/env bash
# Builds the web viewer, serves it on 127.0.0.1, loads it in headless Chromium running the
# default scene (`?run=20`: 20 steps a frame), and checks that it started and kept running (the
# page's message stays hidden: no start failure, no panic) and drew (the screenshot is far
# from blank), then runs `?bench` (web/bench.sh: it fails below 500 steps/s), and again on a
# site without worker.js (the page's own runner must take over). Needs python3 and chromium.
# Usage: web/smoke-test.sh [SCREENSHOT.png]   (default /tmp/web.png)
set -euo pipefail
cd "$(dirname "$0")/.."
shot=${1:-/tmp/web.png}

web/build.sh

# shellcheck source=web/serve.sh
. web/serve.sh
page="${url}?run=20"

# No GPU: WebGL 2 from SwiftShader, Chromium's CPU renderer (which it offers to pages only when
# asked: --enable-unsafe-swiftshader). Virtual time lets the page load the module, start and
# draw a few frames before the capture.
browser=(chromium --headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader
  --user-data-dir="$work/profile" --virtual-time-budget=8000 --window-size=1280,800)
"${browser[@]}" --screenshot="$shot" "$page" >"$work/screenshot.log" 2>&1 || {
  cat "$work/screenshot.log" >&2
  echo "error: chromium could not take the screenshot" >&2
  exit 1
}
"${browser[@]}" --dump-dom "$page" >"$work/dom.html" 2>"$work/dom.log" || {
  cat "$work/dom.log" >&2
  echo "error: chromium could not load the page" >&2
  exit 1
}

# start() hides the message when the viewer runs and marks it as an error when it fails.
if ! grep -Eq '<p id="message" hidden=' "$work/dom.html"; then
  echo "error: the viewer did not start; the page says:" >&2
  grep -o '<p id="message"[^<]*</p>' "$work/dom.html" >&2 || cat "$work/dom.html" >&2
  exit 1
fi
echo "the viewer started and ran without a panic (the page's message is hidden)"
python3 web/png_check.py "$shot"
echo "screenshot: $shot"

# The web viewer's speed: `?bench` in real time, the default scene at max speed for 10 s
# (web/bench.sh prints its line and fails below its floor, 500 steps/s).
web/bench.sh
# A site whose worker script does not load: the page steps the simulation itself (a floor of
# 100 steps/s: it shares the page's thread with the drawing).
NO_WORKER=1 FLOOR=100 web/bench.sh
