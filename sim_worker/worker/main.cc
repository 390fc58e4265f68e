// `uavfarm-worker`: leases episodes from the coordinator and runs them; serves SimWorker.Execute.
//
// Every flag can also be set from the environment as UAVFARM_<FLAG> (UAVFARM_COORDINATOR,
// UAVFARM_SLOTS, ...); the command line wins. Episodes in flight grow while the gateway admits
// their calls at once (up to --slots) and compute on --cpus slots, so a worker waiting on a
// slow model still keeps the model busy. One bearer token (--auth_token_file) is sent to both
// the coordinator and the gateway and, with --listen, required of Execute callers.
// SIGTERM/SIGINT: stop leasing, finish and report the episodes in progress (for at most
// --drain_timeout seconds; then they are cancelled and their leases left to expire, so another
// worker redoes them), then exit.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "base/log.h"
#include "base/rpc/env_flags.h"
#include "base/rpc/rpc_security.h"
#include "base/rpc/rpc_server.h"
#include "base/version.h"
#include "sim_worker/episode/closed_loop.h"
#include "sim_worker/worker/execute_service.h"
#include "sim_worker/worker/in_flight_window.h"
#include "sim_worker/worker/pull_loop.h"

ABSL_FLAG(std::string, coordinator, "127.0.0.1:7411", "Coordinator address (host:port)");
ABSL_FLAG(std::string, gateway, "127.0.0.1:7412", "LLM gateway gRPC address (host:port)");
ABSL_FLAG(std::string, worker_id, "", "Worker name (default: hostname-pid)");
ABSL_FLAG(int, slots, 0,
          "Most episodes in flight at once (0 = as many as the gateway admits, up to 1024); "
          "episodes waiting on the LLM use no CPU");
ABSL_FLAG(int, cpus, 0, "Episodes computing at once (0 = one per core)");
ABSL_FLAG(std::string, listen, "", "Serve SimWorker.Execute here (host:port); empty = no");
ABSL_FLAG(std::string, health_listen, "",
          "Plaintext host:port serving only gRPC health checking (for kubelet/Docker probes)");
ABSL_FLAG(double, heartbeat, 2, "Heartbeat period in seconds (keep well below the lease TTL)");
ABSL_FLAG(double, rpc_timeout, 10, "Deadline of each coordinator call in seconds");
ABSL_FLAG(double, max_backoff, 5, "Cap of the reconnect backoff in seconds");
ABSL_FLAG(double, drain_timeout, 0,
          "On SIGTERM, seconds to finish episodes in progress before cancelling them (0 = no "
          "limit; keep below the pod's terminationGracePeriodSeconds)");
ABSL_FLAG(bool, exit_when_idle, false, "Exit once the coordinator has no work");
ABSL_FLAG(bool, log_episodes, false,
          "Log every lease taken and every report sent at info level (else they are verbose)");
ABSL_FLAG(std::string, auth_token_file, "",
          "File holding the farm's bearer token (sent to coordinator and gateway)");
ABSL_FLAG(std::string, auth_token_env, "",
          "Name of an environment variable holding that token (instead of a file)");
ABSL_FLAG(bool, tls, false, "Speak TLS to the coordinator and the gateway");
ABSL_FLAG(std::string, tls_ca, "",
          "PEM CA that signed the coordinator's and gateway's certificates (implies --tls; "
          "empty = system roots)");
ABSL_FLAG(std::string, tls_cert, "",
          "PEM certificate: client certificate for mutual TLS, and the --listen server's own");
ABSL_FLAG(std::string, tls_key, "", "PEM private key of --tls_cert");
ABSL_FLAG(std::string, tls_client_ca, "",
          "PEM CA: Execute callers on --listen must present a certificate it signed");
ABSL_FLAG(std::string, tls_server_name, "",
          "Verify the coordinator's and gateway's certificates under this name");

namespace {

using uavfarm::rpc::ClientSecurity;

int Fail(const absl::Status& status) {
  uavfarm::base::LogError("worker", status.message());
  return 1;
}

// SimWorker.Execute behind the bearer-token check.
class GuardedExecute final : public uavfarm::v1::SimWorker::Service {
 public:
  explicit GuardedExecute(std::string token) : guard_(std::move(token), "uavfarm-worker") {}
  grpc::Status Execute(grpc::ServerContext* context, const uavfarm::v1::ExecuteRequest* request,
                       uavfarm::v1::ExecuteResponse* response) override {
    if (grpc::Status s = guard_.Check(*context, "/uavfarm.v1.SimWorker/Execute"); !s.ok()) {
      return s;
    }
    return inner_.Execute(context, request, response);
  }

 private:
  uavfarm::worker::ExecuteService inner_;
  uavfarm::rpc::CallGuard guard_;
};

// --worker_id, or host-pid.
std::string WorkerId() {
  std::string worker_id = absl::GetFlag(FLAGS_worker_id);
  if (worker_id.empty()) {
    char host[256] = "worker";
    gethostname(host, sizeof host - 1);
    worker_id = absl::StrCat(host, "-", getpid());
  }
  return worker_id;
}

// How the worker connects to the coordinator and the gateway.
ClientSecurity ClientSecurityFromFlags(const std::string& token) {
  ClientSecurity client;
  client.bearer_token = token;
  client.tls = absl::GetFlag(FLAGS_tls);
  client.tls_ca_file = absl::GetFlag(FLAGS_tls_ca);
  client.tls_server_name = absl::GetFlag(FLAGS_tls_server_name);
  // The worker's certificate doubles as its client certificate where a client CA is enforced.
  if (uavfarm::rpc::TlsEnabled(client)) {
    client.tls_cert_file = absl::GetFlag(FLAGS_tls_cert);
    client.tls_key_file = absl::GetFlag(FLAGS_tls_key);
  }
  return client;
}

// The Execute and health server of --listen and --health_listen; null when neither is set.
absl::StatusOr<std::unique_ptr<uavfarm::rpc::RpcServer>> StartServer(const std::string& token,
                                                                     GuardedExecute& execute) {
  uavfarm::rpc::RpcServerOptions rpc;
  rpc.listen = absl::GetFlag(FLAGS_listen);
  rpc.health_listen = absl::GetFlag(FLAGS_health_listen);
  rpc.security.bearer_token = token;
  rpc.security.tls_cert_file = absl::GetFlag(FLAGS_tls_cert);
  rpc.security.tls_key_file = absl::GetFlag(FLAGS_tls_key);
  rpc.security.tls_client_ca_file = absl::GetFlag(FLAGS_tls_client_ca);
  rpc.health_names = {"uavfarm.v1.SimWorker"};
  if (rpc.listen.empty() && rpc.health_listen.empty()) return nullptr;
  // Without --listen the main port is a loopback one with only health and reflection.
  if (rpc.listen.empty()) rpc.listen = "127.0.0.1:0";
  std::vector<grpc::Service*> services;
  if (!absl::GetFlag(FLAGS_listen).empty()) services.push_back(&execute);
  if (services.empty()) rpc.security = {};
  return uavfarm::rpc::RpcServer::Start(rpc, services);
}

uavfarm::worker::PullLoopOptions PullLoopOptionsFromFlags(
    const std::string& worker_id, std::shared_ptr<uavfarm::episode::CpuSlots> cpu,
    std::shared_ptr<uavfarm::worker::InFlightWindow> window) {
  uavfarm::worker::PullLoopOptions options;
  options.worker_id = worker_id;
  options.heartbeat = absl::Seconds(absl::GetFlag(FLAGS_heartbeat));
  options.rpc_timeout = absl::Seconds(absl::GetFlag(FLAGS_rpc_timeout));
  options.max_backoff = absl::Seconds(absl::GetFlag(FLAGS_max_backoff));
  options.exit_when_idle = absl::GetFlag(FLAGS_exit_when_idle);
  options.coordinator_name = absl::GetFlag(FLAGS_coordinator);
  options.log_episodes = absl::GetFlag(FLAGS_log_episodes);
  options.cpu = std::move(cpu);
  options.window = std::move(window);
  return options;
}

// Waits for the draining `loop` (run by `loop_thread`) to end; past --drain_timeout the
// episodes still in progress are cancelled.
void JoinWithinDrainTimeout(uavfarm::worker::PullLoop& loop, std::thread& loop_thread,
                            const std::string& worker_id) {
  const double drain_timeout = absl::GetFlag(FLAGS_drain_timeout);
  if (drain_timeout <= 0) {
    loop_thread.join();
    return;
  }
  absl::Notification drained;
  std::thread watchdog([&] {
    if (drained.WaitForNotificationWithTimeout(absl::Seconds(drain_timeout))) return;
    uavfarm::base::LogWarning(
        "worker",
        absl::StrFormat("drain timeout %gs: cancelling episodes in progress (their leases "
                        "expire and are redone elsewhere)",
                        drain_timeout),
        {{"worker", worker_id}});
    loop.Stop(/*drain=*/false);
  });
  loop_thread.join();
  drained.Notify();
  watchdog.join();
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "uavfarm-worker [--coordinator ADDR] [--gateway ADDR] [--auth_token_file F] [--tls_ca CA]");
  if (absl::Status s = uavfarm::rpc::ApplyEnvironmentToFlags(); !s.ok()) return Fail(s);
  uavfarm::SetVersionFlag("uavfarm-worker");
  absl::ParseCommandLine(argc, argv);
  uavfarm::base::InitLogFromFlags();
  const std::string worker_id = WorkerId();
  absl::StatusOr<std::string> token = uavfarm::rpc::ResolveBearerToken(
      absl::GetFlag(FLAGS_auth_token_env), absl::GetFlag(FLAGS_auth_token_file));
  if (!token.ok()) return Fail(token.status());

  const ClientSecurity client = ClientSecurityFromFlags(*token);

  // Block the stop signals before any thread starts, then wait for one below.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  GuardedExecute execute(*token);
  absl::StatusOr<std::unique_ptr<uavfarm::rpc::RpcServer>> started = StartServer(*token, execute);
  if (!started.ok()) return Fail(started.status());
  std::unique_ptr<uavfarm::rpc::RpcServer> server = *std::move(started);

  auto gateway = uavfarm::rpc::MakeChannel(absl::GetFlag(FLAGS_gateway), client);
  if (!gateway.ok()) return Fail(gateway.status());
  grpc::ChannelArguments coordinator_args;
  coordinator_args.SetMaxReceiveMessageSize(64 << 20);
  auto coordinator =
      uavfarm::rpc::MakeChannel(absl::GetFlag(FLAGS_coordinator), client, coordinator_args);
  if (!coordinator.ok()) return Fail(coordinator.status());
  // Episodes in flight follow what the gateway admits; they compute on one CPU slot per core.
  auto cpu = std::make_shared<uavfarm::episode::CpuSlots>(absl::GetFlag(FLAGS_cpus));
  const int max_in_flight = absl::GetFlag(FLAGS_slots) > 0
                                ? absl::GetFlag(FLAGS_slots)
                                : uavfarm::worker::InFlightWindow::kDefaultMax;
  auto window = std::make_shared<uavfarm::worker::InFlightWindow>(
      std::min(cpu->slots(), max_in_flight), max_in_flight);
  uavfarm::episode::RunnerOptions runner_options;
  runner_options.worker_id = worker_id;
  runner_options.llm.on_response = uavfarm::worker::WindowObserver(window, cpu);
  std::unique_ptr<uavfarm::episode::EpisodeRunner> runner =
      uavfarm::episode::MakeClosedLoopRunner(*gateway, runner_options);

  uavfarm::worker::PullLoop loop(*coordinator, runner.get(),
                                 PullLoopOptionsFromFlags(worker_id, cpu, window));
  // The loop ending by itself (--exit_when_idle) wakes the signal wait with SIGTERM.
  std::atomic<bool> finished_alone{false};
  std::thread loop_thread([&] {
    loop.Run();
    finished_alone = true;
    kill(getpid(), SIGTERM);
  });
  uavfarm::base::LogInfo(
      "worker",
      absl::StrFormat("up to %d episodes in flight on %d CPU slot(s), coordinator "
               "%s, gateway %s (%s, %s)%s%s%s%s",
               max_in_flight, cpu->slots(),
               absl::GetFlag(FLAGS_coordinator).c_str(),
               absl::GetFlag(FLAGS_gateway).c_str(),
               uavfarm::rpc::TlsEnabled(client) ? "tls" : "plaintext",
               token->empty() ? "no token" : "bearer token",
               server && !absl::GetFlag(FLAGS_listen).empty() ? ", Execute on " : "",
               server && !absl::GetFlag(FLAGS_listen).empty() ? server->address().c_str() : "",
               server && !server->health_address().empty() ? ", health on " : "",
               server ? server->health_address().c_str() : ""),
      {{"worker", worker_id}});
  int received = 0;
  sigwait(&signals, &received);
  if (!finished_alone) {
    uavfarm::base::LogInfo(
        "worker", absl::StrCat("signal ", received, ": finishing episodes in progress"),
        {{"worker", worker_id}});
  }
  if (server) server->SetServing(false);
  loop.Stop(/*drain=*/true);
  JoinWithinDrainTimeout(loop, loop_thread, worker_id);
  if (server) server->Shutdown(absl::Seconds(2));
  const int reported = loop.episodes_reported();
  uavfarm::base::LogInfo("worker", absl::StrCat("stopped after ", reported, " episodes"),
                         {{"worker", worker_id}});
  return 0;
}
