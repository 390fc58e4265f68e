#!/usr/bin/env bash
# Runs the smoke sweep, serves it with `uavfarm view`, and loads the viewer in headless Chromium
# as a person would: the episode page of a chosen episode must show that episode's code and
# observation, the tables page its tables, and the console must stay silent (no script error,
# no failed load). Then the same for the static site opened from file://. Screenshots of the
# pages land in OUT_DIR (the test's build directory) for a person to look at.
# Usage: viewer_browser_test.sh SOURCE_DIR BIN_DIR CLGSCE_DIR OUT_DIR
set -euo pipefail
src=$1 bin=$2 clgsce=$3 out=$4
fail() { echo "viewer_browser_test: $*" >&2; exit 1; }
chromium=$(command -v chromium || true)
[ -n "$chromium" ] || fail "chromium not found: run scripts/setup-deps as root (Debian's chromium)"

work=$(mktemp -d)
viewer_pid=
cleanup() {
  [ -n "$viewer_pid" ] && kill "$viewer_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
mkdir -p "$out"

"$bin/uavfarm" run "$src/specs/smoke.textproto" --clgsce "$clgsce" --run_root "$work/runs" \
  > "$work/run.log" 2>&1 || { cat "$work/run.log" >&2; fail "smoke run failed"; }
run="$work/runs/smoke"

# A CLGSCE episode that needed a refinement: an evaluator reply and feedback to show.
key=$("$bin/uavfarm" episodes "$run" --method clgsce --json | python3 -c '
import json, sys
rows = json.load(sys.stdin)
rows.sort(key=lambda r: -r["iterations"])
print(rows[0]["key"])')
[ -n "$key" ] || fail "no clgsce episode in the smoke run"

# The transcript in the terminal: the prompts' texts rebuilt from the recorded hashes.
"$bin/uavfarm" show "$run" "$key" --full > "$work/show.txt" || fail "uavfarm show failed"
grep -q "messages sent, generator's then evaluator's:" "$work/show.txt" ||
  { head -40 "$work/show.txt" >&2; fail "show could not rebuild the prompts of $key"; }

"$bin/uavfarm" view "$run" --port 0 > "$work/view.log" 2>&1 &
viewer_pid=$!
port=
for _ in $(seq 300); do
  port=$(grep -o '127\.0\.0\.1:[0-9]*' "$work/view.log" | head -1 | cut -d: -f2 || true)
  [ -n "$port" ] && break
  sleep 0.1
done
[ -n "$port" ] || { cat "$work/view.log" >&2; fail "uavfarm view did not start"; }
base="http://127.0.0.1:$port"

# What the episode page must show: its last iteration's code and observation, from the API.
curl -sf "$base/api/episode?id=$(python3 -c 'import sys, urllib.parse; print(urllib.parse.quote(sys.argv[1], safe=""))' "$key")" \
  > "$work/episode.json" || fail "GET /api/episode failed"

# chrome URL NAME: loads URL headless, writes NAME.html (the DOM after scripts ran), NAME.log
# (the browser's log, console messages included) and NAME.png.
chrome() {
  local url=$1 name=$2
  local flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run
               --disable-background-networking --disable-component-update --disable-sync
               --enable-logging=stderr --v=0 --virtual-time-budget=5000 --window-size=1300,1800)
  timeout 150 "$chromium" "${flags[@]}" --user-data-dir="$work/profile-$name" --dump-dom "$url" \
    > "$work/$name.html" 2> "$work/$name.log" || fail "chromium could not load $url"
  timeout 150 "$chromium" "${flags[@]}" --user-data-dir="$work/profile-$name-shot" \
    --screenshot="$out/$name.png" "$url" > /dev/null 2>&1 || fail "chromium could not screenshot $url"
  if grep -a 'CONSOLE' "$work/$name.log" | grep -q .; then
    grep -a 'CONSOLE' "$work/$name.log" >&2
    fail "$name: the console was not silent"
  fi
}

# check_page NAME: the DOM's text holds the episode's code (first and last lines), observation,
# and key.
check_page() {
  python3 - "$work/episode.json" "$work/$1.html" "$1" <<'PY'
import html, json, re, sys
episode = json.load(open(sys.argv[1]))
page = open(sys.argv[2], encoding="utf-8").read()
# The text a person sees: tags dropped, entities decoded, code lines one per <div>.
text = html.unescape(re.sub(r"<[^>]+>", "", re.sub(r"</div>", "\n", page)))
it = max(episode["iterations"], key=lambda i: i["iteration"])
want = [episode["key"], it["observation"].strip()]
lines = [l for l in it["code"].splitlines() if l.strip()]
want += [lines[0].strip(), lines[-1].strip()]
missing = [w for w in want if w not in text]
if missing:
    sys.exit(f"{sys.argv[3]}: the page does not show {missing!r}")
if "Error:" in text:
    sys.exit(f"{sys.argv[3]}: the page shows an error")
PY
}

enc_key=$(python3 -c 'import sys, urllib.parse; print(urllib.parse.quote(sys.argv[1], safe="/"))' "$key")
chrome "$base/#/episode?id=$enc_key" episode
check_page episode || fail "served episode page"
grep -q 'id="fig-topdown"' "$work/episode.html" || fail "episode page has no flight figure"
grep -q 'id="actions"' "$work/episode.html" || fail "episode page has no action table"
# The smoke run is synthetic: the episode page says so before anything else.
grep -q 'id="synthetic-banner"[^>]*>SYNTHETIC LLM' "$work/episode.html" || fail "episode page has no synthetic banner"

chrome "$base/" tables
grep -q 'Success rate and completeness per method' "$work/tables.html" || fail "tables page has no method table"
grep -q 'href="#/episodes?method=' "$work/tables.html" || fail "table cells do not link to their episodes"
grep -q 'id="synthetic-banner"' "$work/tables.html" || fail "overview page has no synthetic banner"

chrome "$base/#/episodes?method=clgsce" episodes
python3 - "$work/episodes.html" <<'PY' || fail "episodes page"
import re, sys
page = open(sys.argv[1], encoding="utf-8").read()
rows = re.findall(r'<tr><td class="text"><a href="#/episode\?id=([^"]+)"', page)
if not rows or any(not r.startswith("clgsce%2F") and not r.startswith("clgsce/") for r in rows):
    sys.exit(f"the method filter did not hold: {rows[:3]}")
PY

# The static site, opened from the file system with no server.
"$bin/uavfarm" view "$run" --static "$work/site" > /dev/null || fail "uavfarm view --static failed"
kill "$viewer_pid"; wait "$viewer_pid" 2>/dev/null || true; viewer_pid=
chrome "file://$work/site/index.html#/episode?id=$enc_key" static-episode
check_page static-episode || fail "static episode page"
echo "viewer_browser_test: ok (screenshots in $out)"
