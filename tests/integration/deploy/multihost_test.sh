#!/usr/bin/env bash
# The farm across three "hosts": network namespaces made by this test, joined by veth pairs.
#
#   multihost_test.sh BIN_DIR TEST_DIR CLGSCE_DIR
#
#   farm ns:  gateway + coordinator   10.77.0.1/30 (to w1), 10.77.0.5/30 (to w2)
#   w1 ns:    worker w1               10.77.0.2/30
#   w2 ns:    worker w2               10.77.0.6/30
# Every address lives only on veth interfaces inside these namespaces; nothing is sent to any
# other address. All traffic is TLS with the farm token.
#  1. A synthetic sweep completes across both workers (each runs some of it).
#  2. A second sweep starts; while w1 holds a lease its link is cut (ip link set down). The
#     lease expires, w2 redoes the episode, the sweep completes, and the journal holds every
#     episode exactly once, with the cut-off episodes finished by w2.
# Needs root (ip netns); exits 77 (skipped) with a message without it. The namespaces and every
# process are removed on every exit path.
set -euo pipefail
bin="${1:?BIN_DIR}"
here="${2:?TEST_DIR}"
clgsce="${3:?CLGSCE_DIR}"

skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "needs root to create network namespaces"
command -v ip >/dev/null || skip "iproute2 (ip) not installed"
for b in uavfarm-coordinator uavfarm-worker uavfarm-gateway uavfarm-health-probe deploy_farm_client; do
  [ -x "$bin/$b" ] || skip "$bin/$b not built"
done
[ -d "$clgsce/task_sets" ] || skip "CLGSCE data not found at $clgsce"

tag="uf$$"
ns_farm="$tag-farm" ns_w1="$tag-w1" ns_w2="$tag-w2"
work="$(mktemp -d /tmp/uavfarm-multihost.XXXXXX)"
pids=()
cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  for ns in "$ns_farm" "$ns_w1" "$ns_w2"; do ip netns del "$ns" 2>/dev/null || true; done
  if [ $rc -ne 0 ] && [ $rc -ne 77 ]; then
    for f in "$work"/*.log; do echo "----- $f"; tail -n 40 "$f"; done
  fi
  rm -rf "$work"
}
trap cleanup EXIT INT TERM

# shellcheck source=test_lib.sh
source "$(dirname "$0")/test_lib.sh"

# ---- the network ----------------------------------------------------------------------------
ip netns add "$ns_farm" 2>/dev/null || skip "cannot create network namespaces here"
ip netns add "$ns_w1"
ip netns add "$ns_w2"
link() {  # worker ns, farm-side ifname, worker-side ifname, farm address, worker address
  ip link add "$2" type veth peer name "$3"
  ip link set "$2" netns "$ns_farm"
  ip link set "$3" netns "$1"
  ip -n "$ns_farm" addr add "$4/30" dev "$2"
  ip -n "$1" addr add "$5/30" dev "$3"
  ip -n "$ns_farm" link set "$2" up
  ip -n "$1" link set "$3" up
}
link "$ns_w1" "${tag}f1" "${tag}w1" 10.77.0.1 10.77.0.2
link "$ns_w2" "${tag}f2" "${tag}w2" 10.77.0.5 10.77.0.6
for ns in "$ns_farm" "$ns_w1" "$ns_w2"; do ip -n "$ns" link set lo up; done

# ---- configuration --------------------------------------------------------------------------
"$here/make-test-certs.sh" "$work/certs" || skip "cannot make test certificates"
token="farm-token-$(od -An -N8 -tx8 /dev/urandom | tr -d ' ')"
printf '%s\n' "$token" > "$work/token"
# Real LLM latency (half the synthetic model's) so episodes last long enough to be cut off.
cat > "$work/latency.textproto" <<'EOF'
latency { wall_time_scale: 0.5 }
EOF
cat > "$work/gateway.textproto" <<EOF
profiles {
  name: "synthetic"
  provider: "synthetic"
  model: "multihost"
  base_url: "$work/latency.textproto"
  max_concurrency: 8
}
EOF
spec() {  # name, seed, tasks
  cat > "$work/$1.textproto" <<EOF
name: "$1"
seed: $2
suites { clgsce { directory: "$clgsce" set: "basic" } }
task_filter: "$3"
methods { name: "gsce" }
methods { name: "clgsce" }
repetitions: 1
iteration_caps: [2]
generator_profile: "synthetic"
evaluator_profile: "synthetic"
EOF
}
spec first 11 "1-3"
spec second 12 "4-9"

tls_server=(--tls_cert="$work/certs/server.crt" --tls_key="$work/certs/server.key")

# ---- the farm -------------------------------------------------------------------------------
# Started with `ip netns exec` directly (not through a function) so $! is the service itself:
# ip execs the binary in place, and cleanup can kill it by that pid.
ip netns exec "$ns_farm" "$bin/uavfarm-gateway" --config="$work/gateway.textproto" \
  --grpc_address=0.0.0.0:7412 --http_address= --health_address=127.0.0.1:7491 \
  --auth_token_file="$work/token" "${tls_server[@]}" > /dev/null 2> "$work/gateway.log" &
pids+=("$!")
ip netns exec "$ns_farm" "$bin/uavfarm-coordinator" --listen=0.0.0.0:7411 \
  --health_listen=127.0.0.1:7490 --journal="$work/journal.db" --run_root="$work/runs" \
  --lease_ttl=3 --auth_token_file="$work/token" "${tls_server[@]}" \
  > /dev/null 2> "$work/coordinator.log" &
coordinator_pid=$!
pids+=("$coordinator_pid")
probe() { ip netns exec "$ns_farm" "$bin/uavfarm-health-probe" --timeout=1 "$@" 2>/dev/null; }
wait_for 30 probe --address=127.0.0.1:7490 --service=uavfarm.v1.Coordinator \
  || fail "coordinator not SERVING"
wait_for 30 probe --address=127.0.0.1:7491 --service=uavfarm.v1.LlmGateway \
  || fail "gateway not SERVING"

# At most two episodes in flight per worker, so both share every sweep: an unbounded window
# lets whichever worker grows first lease a sweep this small whole.
start_worker() {  # ns, id, farm address
  ip netns exec "$1" "$bin/uavfarm-worker" --worker_id="$2" --coordinator="$3:7411" \
    --gateway="$3:7412" --auth_token_file="$work/token" --tls_ca="$work/certs/ca.crt" --slots=2 \
    --heartbeat=0.5 --rpc_timeout=2 --max_backoff=1 --log_episodes \
    --health_listen=127.0.0.1:7490 > /dev/null 2> "$work/$2.log" &
  pids+=("$!")
}
start_worker "$ns_w1" w1 10.77.0.1
start_worker "$ns_w2" w2 10.77.0.5
wait_for 30 ip netns exec "$ns_w1" "$bin/uavfarm-health-probe" --address=127.0.0.1:7490 \
  2>/dev/null || fail "worker w1 not SERVING"

client=(ip netns exec "$ns_farm" "$bin/deploy_farm_client" --coordinator=127.0.0.1:7411
        --auth_token_file="$work/token" --tls_ca="$work/certs/ca.crt")

# ---- 1. a sweep across both workers ----------------------------------------------------------
first="$("${client[@]}" submit --spec="$work/first.textproto" 2>> "$work/client.log")"
"${client[@]}" wait --sweep="$first" --timeout=90 2>> "$work/client.log" \
  || fail "first sweep did not complete"
for w in w1 w2; do
  grep -q "episode reported" "$work/$w.log" || fail "worker $w ran no episode of the first sweep"
done

# ---- 2. cut w1 off while it holds a lease -----------------------------------------------------
held_by_w1() {  # episodes w1 leased and never reported, one per line
  grep "episode leased" "$work/w1.log" | grep -o " episode=[^ ]*" | cut -d= -f2 | sort -u \
    > "$work/w1.leased"
  grep "episode reported" "$work/w1.log" | grep -o " episode=[^ ]*" | cut -d= -f2 | sort -u \
    > "$work/w1.reported"
  comm -23 "$work/w1.leased" "$work/w1.reported"
}
second="$("${client[@]}" submit --spec="$work/second.textproto" 2>> "$work/client.log")"
w1_holds_a_lease() { [ -n "$(held_by_w1)" ]; }
wait_for 60 w1_holds_a_lease || fail "w1 never held a lease of the second sweep"
ip -n "$ns_w1" link set "${tag}w1" down
cut_off="$(held_by_w1 | paste -sd, -)"
echo "cut w1 off holding: $cut_off"
"${client[@]}" wait --sweep="$second" --timeout=120 2>> "$work/client.log" \
  || fail "second sweep did not complete after w1 was cut off"
for e in ${cut_off//,/ }; do
  grep -q "episode leased .* episode=$e " "$work/w2.log" || fail "w2 never leased cut-off episode $e"
done

# Stop the coordinator gracefully, then check the journal it closed.
kill -TERM "$coordinator_pid"
wait "$coordinator_pid" || fail "coordinator exited non-zero on SIGTERM"
"$bin/deploy_farm_client" verify --journal="$work/journal.db" --sweep="$first" \
  || fail "first sweep: not every episode exactly once"
"$bin/deploy_farm_client" verify --journal="$work/journal.db" --sweep="$second" \
  --redone_by=w2 --episodes="$cut_off" || fail "second sweep: exactly-once or redo check failed"
if grep -l -e "$token" "$work"/*.log; then fail "a log line holds the token"; fi
echo "PASS: sweep across namespaces; cut-off worker's leases expired and were redone by w2"
