// `uavfarm-health-probe`: one gRPC health check, for Docker HEALTHCHECK and exec probes.
// Exit status 0 = SERVING, 1 = anything else (NOT_SERVING, unknown service, unreachable), with
// one line on stderr saying which (the probe's answer, a plain line, not a log event). Flags
// also come from UAVFARM_PROBE_<FLAG>.
#include <cstdio>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/time/time.h"
#include "base/log.h"
#include "base/rpc/env_flags.h"
#include "base/rpc/rpc_security.h"
#include "base/rpc/rpc_server.h"

ABSL_FLAG(std::string, address, "127.0.0.1:7490", "host:port to check (a --health_listen port)");
ABSL_FLAG(std::string, service, "", "Service name to check; empty = the server overall");
ABSL_FLAG(double, timeout, 3, "Seconds to wait for the answer");
ABSL_FLAG(bool, tls, false, "Speak TLS (for probing a main port)");
ABSL_FLAG(std::string, tls_ca, "", "PEM CA that signed the server's certificate (implies --tls)");
ABSL_FLAG(std::string, tls_server_name, "", "Verify the server's certificate under this name");

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage("uavfarm-health-probe [--address HOST:PORT] [--service NAME]");
  if (absl::Status s = uavfarm::rpc::ApplyEnvironmentToFlags("UAVFARM_PROBE_"); !s.ok()) {
    std::fprintf(stderr, "uavfarm-health-probe: %s\n", std::string(s.message()).c_str());
    return 1;
  }
  absl::ParseCommandLine(argc, argv);
  uavfarm::base::InitLogFromFlags();
  uavfarm::rpc::ClientSecurity security;
  security.tls = absl::GetFlag(FLAGS_tls);
  security.tls_ca_file = absl::GetFlag(FLAGS_tls_ca);
  security.tls_server_name = absl::GetFlag(FLAGS_tls_server_name);
  auto channel = uavfarm::rpc::MakeChannel(absl::GetFlag(FLAGS_address), security);
  if (!channel.ok()) {
    std::fprintf(stderr, "uavfarm-health-probe: %s\n", std::string(channel.status().message()).c_str());
    return 1;
  }
  std::string detail;
  const uavfarm::rpc::HealthState state = uavfarm::rpc::CheckHealth(
      *channel, absl::GetFlag(FLAGS_service), absl::Seconds(absl::GetFlag(FLAGS_timeout)), &detail);
  std::fprintf(stderr, "%s%s%s: %s%s%s\n", absl::GetFlag(FLAGS_address).c_str(),
               absl::GetFlag(FLAGS_service).empty() ? "" : " ",
               absl::GetFlag(FLAGS_service).c_str(), uavfarm::rpc::HealthStateName(state),
               detail.empty() ? "" : " ", detail.c_str());
  return state == uavfarm::rpc::HealthState::kServing ? 0 : 1;
}
