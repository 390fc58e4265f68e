#!/usr/bin/env bash
# Token and TLS between real farm processes on loopback, health probes, and a graceful stop.
#
#   auth_tls_test.sh BIN_DIR TEST_DIR CLGSCE_DIR
#
# A coordinator that requires TLS and a bearer token, with a plaintext health port:
#  1. the health probe sees SERVING on the health port (no TLS, no token needed there);
#  2. a worker with the wrong token is refused: UNAUTHENTICATED in its log, naming the
#     coordinator; the coordinator logs the refusal naming the worker's address;
#  3. a worker speaking plaintext to the TLS port gets UNAVAILABLE, naming the coordinator;
#  4. a worker with the right token and the farm CA gets through (exits when idle, no refusal);
#  5. no log line anywhere holds either token;
#  6. SIGTERM: the coordinator reports NOT_SERVING/stops, exits 0 and closes its journal (the
#     SQLite WAL is checkpointed away).
set -euo pipefail
bin="${1:?BIN_DIR}"
here="${2:?TEST_DIR}"
for b in uavfarm-coordinator uavfarm-worker uavfarm-health-probe; do
  [ -x "$bin/$b" ] || { echo "SKIP: $bin/$b not built"; exit 77; }
done

work="$(mktemp -d /tmp/uavfarm-auth-tls.XXXXXX)"
pids=()
cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  if [ $rc -ne 0 ] && [ $rc -ne 77 ]; then
    for f in "$work"/*.log; do echo "----- $f"; tail -n 30 "$f"; done
  fi
  rm -rf "$work"
}
trap cleanup EXIT INT TERM

# shellcheck source=test_lib.sh
source "$(dirname "$0")/test_lib.sh"

"$here/make-test-certs.sh" "$work/certs" || { echo "SKIP: cannot make test certificates"; exit 77; }
token="farm-token-$(od -An -N8 -tx8 /dev/urandom | tr -d ' ')"
wrong="wrong-token-$(od -An -N8 -tx8 /dev/urandom | tr -d ' ')"
printf '%s\n' "$token" > "$work/token"
printf '%s\n' "$wrong" > "$work/wrong-token"

# Flags from the environment (UAVFARM_<FLAG>), the rest on the command line.
UAVFARM_LEASE_TTL=5 UAVFARM_SHUTDOWN_GRACE=2 \
"$bin/uavfarm-coordinator" --listen=127.0.0.1:0 --health_listen=127.0.0.1:0 \
  --journal="$work/journal.db" --run_root="$work/runs" --port_file="$work/port" \
  --auth_token_file="$work/token" \
  --tls_cert="$work/certs/server.crt" --tls_key="$work/certs/server.key" \
  2> "$work/coordinator.log" &
coordinator_pid=$!
pids+=("$coordinator_pid")
wait_for 30 test -s "$work/port" || fail "coordinator did not start"
address="$(cat "$work/port")"
health="$(sed -n 's/.*health on \([0-9.:]*\).*/\1/p' "$work/coordinator.log" | head -1)"
[ -n "$health" ] || fail "coordinator did not report its health port"
grep -q "lease ttl 5s" "$work/coordinator.log" || fail "UAVFARM_LEASE_TTL was not applied"
grep -q "from env: UAVFARM_LEASE_TTL UAVFARM_SHUTDOWN_GRACE" "$work/coordinator.log" \
  || fail "coordinator does not log which settings came from the environment"

# 1. Health on the plaintext health port, by overall and by service name.
"$bin/uavfarm-health-probe" --address="$health" 2>> "$work/probe.log" || fail "probe: not SERVING"
"$bin/uavfarm-health-probe" --address="$health" --service=uavfarm.v1.Coordinator \
  2>> "$work/probe.log" || fail "probe: coordinator service not SERVING"
# ... and on the TLS main port when the probe speaks TLS with the farm CA.
"$bin/uavfarm-health-probe" --address="$address" --tls_ca="$work/certs/ca.crt" \
  2>> "$work/probe.log" || fail "probe over TLS: not SERVING"
if "$bin/uavfarm-health-probe" --address="$address" --timeout=2 2>> "$work/probe.log"; then
  fail "a plaintext probe of the TLS port succeeded"
fi

start_worker() {  # name, extra flags...; sets $last_pid
  local name=$1; shift
  "$bin/uavfarm-worker" --worker_id="$name" --coordinator="$address" \
    --gateway=127.0.0.1:1 --heartbeat=0.5 --rpc_timeout=2 --max_backoff=0.5 "$@" \
    > /dev/null 2> "$work/$name.log" &
  last_pid=$!
  pids+=("$last_pid")
}

# 2. Wrong token.
start_worker intruder --auth_token_file="$work/wrong-token" --tls_ca="$work/certs/ca.crt"
intruder=$last_pid
# 3. Right token, but plaintext to a TLS port.
start_worker plain --auth_token_file="$work/token"
plain=$last_pid
wait_for 20 grep -q "refused LeaseEpisodes: UNAUTHENTICATED" "$work/intruder.log" \
  || fail "worker with the wrong token was not refused with UNAUTHENTICATED"
grep -q "coordinator $address refused LeaseEpisodes: UNAUTHENTICATED" "$work/intruder.log" \
  || fail "the worker's refusal line does not name the coordinator"
wait_for 20 grep -q "refused /uavfarm.v1.Coordinator/LeaseEpisodes from ipv4:127.0.0.1:[0-9]*: wrong bearer token" \
  "$work/coordinator.log" || fail "coordinator did not log the refusal with the peer address"
wait_for 20 grep -q "coordinator $address refused LeaseEpisodes: UNAVAILABLE" "$work/plain.log" \
  || fail "plaintext worker was not refused with UNAVAILABLE naming the coordinator"
kill -TERM "$intruder" "$plain"
wait "$intruder" || fail "refused worker did not exit cleanly on SIGTERM"
wait "$plain" || fail "plaintext worker did not exit cleanly on SIGTERM"

# 4. The right token and the farm CA: leases fine (no work, so it exits when idle).
"$bin/uavfarm-worker" --worker_id=member --coordinator="$address" --gateway=127.0.0.1:1 \
  --auth_token_file="$work/token" --tls_ca="$work/certs/ca.crt" --exit_when_idle \
  2> "$work/member.log" || fail "worker with the right token and CA failed"
if grep -q "refused" "$work/member.log"; then fail "worker with the right credentials was refused"; fi
grep -q "stopped after 0 episodes" "$work/member.log" || fail "member worker did not stop cleanly"

# 5. No token in any log.
if grep -l -e "$token" -e "$wrong" "$work"/*.log; then fail "a log line holds a token"; fi

# 6. Graceful stop: NOT_SERVING, exit 0, journal closed (WAL checkpointed and removed).
[ -e "$work/journal.db-wal" ] || fail "journal is not in WAL mode while serving"
kill -TERM "$coordinator_pid"
wait "$coordinator_pid" || fail "coordinator exited non-zero on SIGTERM"
grep -q "journal $work/journal.db closed" "$work/coordinator.log" || fail "no journal-closed line"
if [ -s "$work/journal.db-wal" ]; then fail "journal WAL left behind after SIGTERM"; fi
if "$bin/uavfarm-health-probe" --address="$health" --timeout=1 2>> "$work/probe.log"; then
  fail "health port still SERVING after shutdown"
fi
echo "PASS: token and TLS refusals logged with peers and without tokens; graceful stop"
