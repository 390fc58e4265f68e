// `uavfarm-coordinator`: serves the Coordinator gRPC service over a SQLite journal.
//
// Every flag can also be set from the environment as UAVFARM_<FLAG> (UAVFARM_LISTEN,
// UAVFARM_LEASE_TTL, ...); the command line wins. SIGTERM/SIGINT: report NOT_SERVING, finish
// the calls in flight (up to --shutdown_grace), then close the journal, which checkpoints its
// WAL into the journal file.
#include <signal.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/time.h"
#include "base/file.h"
#include "base/log.h"
#include "base/rpc/env_flags.h"
#include "base/rpc/rpc_security.h"
#include "base/version.h"
#include "coordinator/finisher.h"
#include "coordinator/metrics.h"
#include "coordinator/server.h"

ABSL_FLAG(std::string, listen, "127.0.0.1:7411", "Address to serve on (host:port; port 0 = any)");
ABSL_FLAG(std::string, health_listen, "",
          "Plaintext host:port serving only gRPC health checking (for kubelet/Docker probes)");
ABSL_FLAG(std::string, metrics_listen, "",
          "host:port serving Prometheus metrics on GET /metrics, without a token (empty = off)");
ABSL_FLAG(std::string, journal, "runs/coordinator.db", "SQLite journal file");
ABSL_FLAG(std::string, run_root, "runs", "Reports go to RUN_ROOT/<sweep name>/report/");
ABSL_FLAG(double, lease_ttl, 30, "Seconds a lease lives without a heartbeat");
ABSL_FLAG(std::string, port_file, "", "Write the bound address here once serving (for scripts)");
ABSL_FLAG(std::string, auth_token_file, "",
          "File holding the bearer token every Coordinator call must carry");
ABSL_FLAG(std::string, auth_token_env, "",
          "Name of an environment variable holding that token (instead of a file)");
ABSL_FLAG(std::string, tls_cert, "", "PEM server certificate: serve TLS (with --tls_key)");
ABSL_FLAG(std::string, tls_key, "", "PEM private key of --tls_cert");
ABSL_FLAG(std::string, tls_client_ca, "",
          "PEM CA: require clients to present a certificate it signed (mutual TLS)");
ABSL_FLAG(int, max_message_mb, 64, "Largest request or response in MiB");
ABSL_FLAG(int64_t, max_episodes_per_sweep, uavfarm::coordinator::kDefaultMaxEpisodesPerSweep,
          "Refuse a sweep that expands to more episodes than this");
ABSL_FLAG(int, max_open_sweeps, 64, "Refuse a new sweep while this many run (0 = no bound)");
ABSL_FLAG(int, max_spec_kb, 4096, "Refuse a spec larger than this many KiB (0 = no bound)");
ABSL_FLAG(double, shutdown_grace, 10, "Seconds calls in flight may take to finish on SIGTERM");

namespace {

int Fail(const absl::Status& status) {
  uavfarm::base::LogError("coordinator", status.message());
  return 1;
}

// Best effort, as scripts poll for the file: a port file that cannot be written does not stop
// a serving coordinator.
void WritePortFile(const std::string& path, const std::string& address) {
  uavfarm::base::WriteFileAtomically(path, address + "\n").IgnoreError();
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "uavfarm-coordinator [--listen ADDR] [--journal FILE] [--auth_token_file F] "
      "[--tls_cert C --tls_key K]");
  std::vector<std::string> from_env;
  if (absl::Status s = uavfarm::rpc::ApplyEnvironmentToFlags("UAVFARM_", &from_env); !s.ok()) {
    return Fail(s);
  }
  uavfarm::SetVersionFlag("uavfarm-coordinator");
  absl::ParseCommandLine(argc, argv);
  uavfarm::base::InitLogFromFlags();

  absl::StatusOr<std::string> token = uavfarm::rpc::ResolveBearerToken(
      absl::GetFlag(FLAGS_auth_token_env), absl::GetFlag(FLAGS_auth_token_file));
  if (!token.ok()) return Fail(token.status());
  uavfarm::rpc::RpcServerOptions rpc;
  rpc.listen = absl::GetFlag(FLAGS_listen);
  rpc.health_listen = absl::GetFlag(FLAGS_health_listen);
  rpc.security.bearer_token = *token;
  rpc.security.tls_cert_file = absl::GetFlag(FLAGS_tls_cert);
  rpc.security.tls_key_file = absl::GetFlag(FLAGS_tls_key);
  rpc.security.tls_client_ca_file = absl::GetFlag(FLAGS_tls_client_ca);
  rpc.max_message_bytes = std::max(1, absl::GetFlag(FLAGS_max_message_mb)) << 20;

  uavfarm::coordinator::CoordinatorOptions options;
  const double lease_ttl_s = absl::GetFlag(FLAGS_lease_ttl);
  if (!(lease_ttl_s > 0)) {
    return Fail(absl::InvalidArgumentError("--lease_ttl must be a positive number of seconds"));
  }
  options.lease_ttl = absl::Seconds(lease_ttl_s);
  options.finisher = uavfarm::coordinator::MakeReportFinisher(absl::GetFlag(FLAGS_run_root));
  options.max_episodes_per_sweep = absl::GetFlag(FLAGS_max_episodes_per_sweep);
  options.max_open_sweeps = absl::GetFlag(FLAGS_max_open_sweeps);
  options.max_spec_bytes = static_cast<int64_t>(absl::GetFlag(FLAGS_max_spec_kb)) << 10;

  // Block the stop signals before gRPC starts its threads, then wait for one here.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  auto server = uavfarm::coordinator::CoordinatorServer::Start(absl::GetFlag(FLAGS_journal), rpc,
                                                               options);
  if (!server.ok()) return Fail(server.status());
  std::unique_ptr<uavfarm::coordinator::MetricsServer> metrics;
  if (!absl::GetFlag(FLAGS_metrics_listen).empty()) {
    auto started = uavfarm::coordinator::MetricsServer::Start((*server)->journal(),
                                                              absl::GetFlag(FLAGS_metrics_listen));
    if (!started.ok()) return Fail(started.status());
    metrics = *std::move(started);
  }
  const std::string env_note =
      from_env.empty() ? "" : ", from env: " + absl::StrJoin(from_env, " ");
  const std::string metrics_note = metrics ? ", metrics on " + metrics->address() : "";
  uavfarm::base::LogInfo(
      "coordinator",
      absl::StrFormat("serving on %s (%s, %s), journal %s, lease ttl %gs%s%s%s%s",
               (*server)->address().c_str(),
               uavfarm::rpc::TlsEnabled(rpc.security)
                   ? (rpc.security.tls_client_ca_file.empty() ? "tls" : "mutual tls")
                   : "plaintext",
               token->empty() ? "no token" : "bearer token required",
               absl::GetFlag(FLAGS_journal).c_str(), lease_ttl_s,
               (*server)->health_address().empty() ? "" : ", health on ",
               (*server)->health_address().c_str(),
               metrics_note.c_str(), env_note.c_str()));
  if (!absl::GetFlag(FLAGS_port_file).empty()) {
    WritePortFile(absl::GetFlag(FLAGS_port_file), (*server)->address());
  }
  int received = 0;
  sigwait(&signals, &received);
  uavfarm::base::LogInfo("coordinator",
                         absl::StrFormat("signal %d: draining calls (up to %gs)", received,
                                         absl::GetFlag(FLAGS_shutdown_grace)));
  if (metrics) metrics->Stop();
  (*server)->Shutdown(absl::Seconds(absl::GetFlag(FLAGS_shutdown_grace)));
  server->reset();  // Closes the journal: the WAL is checkpointed into the journal file.
  uavfarm::base::LogInfo("coordinator", absl::StrCat("journal ", absl::GetFlag(FLAGS_journal),
                                                     " closed; stopped"));
  return 0;
}
