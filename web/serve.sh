# Sourced by web/smoke-test.sh and web/bench.sh: checks for python3 and chromium, makes the
# scratch folder $work, serves web/ on a free port of 127.0.0.1 (server pid $server) and waits
# until $url answers. On exit it kills the server and any process the caller lists in
# $extra_pids, and removes $work. NO_WORKER=1 in the environment serves a copy of web/ without
# worker.js (as a site whose worker script failed to load), to try the page's own runner.
for tool in python3 chromium; do
  command -v "$tool" >/dev/null || { echo "error: $tool is missing (Debian: apt-get install $tool)" >&2; exit 1; }
done

work=$(mktemp -d)
server=""
extra_pids=""
stop_serving() {
  for pid in $extra_pids $server; do kill "$pid" 2>/dev/null || true; done
  # Chromium's helper processes may still write its profile for a moment after it is killed.
  for pid in $extra_pids $server; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$work" 2>/dev/null || { sleep 1; rm -rf "$work" || true; }
}
trap stop_serving EXIT

port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
site=web
if [ -n "${NO_WORKER:-}" ]; then
  site="$work/site"
  cp -r web "$site"
  rm "$site/worker.js"
fi
python3 -m http.server -d "$site" "$port" --bind 127.0.0.1 >"$work/server.log" 2>&1 &
server=$!
url="http://127.0.0.1:$port/"
for _ in $(seq 50); do
  python3 -c "import urllib.request; urllib.request.urlopen('$url', timeout=1)" 2>/dev/null && break
  sleep 0.2
done
