#!/usr/bin/env bash
# deploy/local/farm up → uavfarm submit (smoke spec, synthetic LLM) → report → farm down, as a
# user runs it: separate processes on 127.0.0.1, stopped in every outcome.
set -euo pipefail
root="$1"; bin="$2"; clgsce="$3"
dir="$(mktemp -d)"
export UAVFARM_BIN="$bin"
base=$((20000 + RANDOM % 20000))
export UAVFARM_COORDINATOR_PORT=$base UAVFARM_GATEWAY_PORT=$((base + 1)) UAVFARM_GATEWAY_HTTP_PORT=$((base + 2))
cleanup() { "$root/deploy/local/farm" down --dir "$dir" >/dev/null 2>&1 || true; rm -rf "$dir"; }
trap cleanup EXIT

"$root/deploy/local/farm" up --workers 2 --dir "$dir"
"$root/deploy/local/farm" status --dir "$dir" | grep "worker-2: running" >/dev/null
addr="--coordinator=127.0.0.1:$UAVFARM_COORDINATOR_PORT"
sweep=$("$bin/uavfarm" submit "$root/specs/smoke.textproto" --profile synthetic --clgsce "$clgsce" "$addr" \
  --gateway="127.0.0.1:$UAVFARM_GATEWAY_PORT" 2>"$dir/submit.err")
grep -q "100% 32/32" "$dir/submit.err" || { echo "progress did not reach 32/32"; cat "$dir/submit.err"; exit 1; }
# A profile the gateway cannot serve stops the submission before the coordinator sees it.
if out=$("$bin/uavfarm" submit "$root/specs/smoke.textproto" --profile nosuch --clgsce "$clgsce" \
    "$addr" --gateway="127.0.0.1:$UAVFARM_GATEWAY_PORT" 2>&1); then
  echo "a spec naming an unknown profile was submitted"; exit 1
fi
echo "$out" | grep "preflight: unknown model profile 'nosuch'" >/dev/null ||
  { echo "preflight does not say why: $out"; exit 1; }
"$bin/uavfarm" report "$sweep" --format md "$addr" >"$dir/report.md"
head -1 "$dir/report.md" | grep "SYNTHETIC LLM" >/dev/null || { echo "report does not say synthetic"; head -3 "$dir/report.md"; exit 1; }
grep -q "| clgsce |" "$dir/report.md"
"$bin/uavfarm" report "$sweep" --format latex "$addr" | grep 'toprule' >/dev/null
"$root/deploy/local/farm" down --dir "$dir" | grep "farm down" >/dev/null
if ls "$dir"/*.pid >/dev/null 2>&1; then echo "pid files left behind"; exit 1; fi

# A coordinator that requires the farm's token: the CLI is refused without it, served with it.
printf 'farm-secret\n' >"$dir/token"
tport=$((base + 3))
"$bin/uavfarm-coordinator" --listen="127.0.0.1:$tport" --journal="$dir/secured.db" \
    --auth_token_file="$dir/token" >"$dir/secured.log" 2>&1 &
secured=$!
trap 'kill $secured 2>/dev/null || true; cleanup' EXIT
for _ in $(seq 1 100); do (exec 3<>"/dev/tcp/127.0.0.1/$tport") 2>/dev/null && break; sleep 0.1; done
if out=$("$bin/uavfarm" report nope --coordinator="127.0.0.1:$tport" 2>&1); then
  echo "unauthenticated CLI call was served"; exit 1
fi
echo "$out" | grep -i "unauthenticated\|token" >/dev/null || { echo "refusal does not say why: $out"; exit 1; }
out=$("$bin/uavfarm" report nope --coordinator="127.0.0.1:$tport" --auth_token_file="$dir/token" 2>&1 || true)
echo "$out" | grep "unknown sweep id 'nope'" >/dev/null || { echo "token not accepted: $out"; exit 1; }
if grep -r "farm-secret" "$dir"/*.log >/dev/null; then echo "token in a log"; exit 1; fi
echo "local farm: sweep $sweep done, report fetched, farm stopped; token enforced on the CLI"
