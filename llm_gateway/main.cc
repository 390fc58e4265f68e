// uavfarm-gateway: serves uavfarm.v1.LlmGateway over gRPC and an OpenAI-compatible HTTP API.
// Also exports or imports a response cache file (one-shot, then exits).
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "base/file.h"
#include "base/log.h"
#include "base/version.h"
#include "llm_gateway/config.h"
#include "llm_gateway/log.h"
#include "llm_gateway/providers/synthetic/synthetic_provider.h"
#include "llm_gateway/server.h"

ABSL_FLAG(std::string, config, "", "Gateway config (text-format uavfarm.v1.GatewayConfig).");
ABSL_FLAG(std::string, grpc_address, "127.0.0.1:50053",
          "host:port of the gRPC front; empty disables it.");
ABSL_FLAG(std::string, http_address, "127.0.0.1:8089",
          "host:port of the OpenAI-compatible HTTP front; empty disables it.");
ABSL_FLAG(std::string, health_address, "",
          "Plaintext host:port serving only gRPC health checking (for probes); empty = none.");
ABSL_FLAG(std::string, cache_path, "", "Overrides the config's cache_path.");
ABSL_FLAG(std::string, auth_token_env, "",
          "Environment variable holding the bearer token both fronts require.");
ABSL_FLAG(std::string, auth_token_file, "",
          "File holding the bearer token both fronts require.");
ABSL_FLAG(std::string, tls_cert, "", "PEM server certificate: serve TLS on both fronts.");
ABSL_FLAG(std::string, tls_key, "", "PEM private key for --tls_cert.");
ABSL_FLAG(std::string, export_cache, "",
          "Write the cache (or --export_sweep's entries) to this new file and exit.");
ABSL_FLAG(std::string, export_sweep, "", "With --export_cache: only this sweep's entries.");
ABSL_FLAG(std::string, import_cache, "", "Add the entries of this cache file and exit.");

namespace {

using uavfarm::gateway::GatewayServer;
using uavfarm::gateway::GatewayServerOptions;

int Fail(const absl::Status& status) {
  uavfarm::base::LogError("gateway", status.message());
  return 1;
}

absl::StatusOr<std::string> BearerToken() {
  const std::string env = absl::GetFlag(FLAGS_auth_token_env);
  const std::string file = absl::GetFlag(FLAGS_auth_token_file);
  if (!env.empty() && !file.empty()) {
    return absl::InvalidArgumentError("set at most one of --auth_token_env, --auth_token_file");
  }
  if (!env.empty()) {
    const char* v = std::getenv(env.c_str());
    if (v == nullptr || *v == '\0') {
      return absl::FailedPreconditionError(
          absl::StrCat("--auth_token_env: environment variable ", env, " is not set"));
    }
    return std::string(absl::StripAsciiWhitespace(v));
  }
  if (!file.empty()) {
    absl::StatusOr<std::string> text = uavfarm::base::ReadFile(file);
    if (!text.ok()) return absl::NotFoundError(absl::StrCat("--auth_token_file: cannot read ", file));
    std::string token(absl::StripAsciiWhitespace(*text));
    if (token.empty()) return absl::InvalidArgumentError("--auth_token_file: file is empty");
    return token;
  }
  return std::string();
}

absl::Status SplitHostPort(const std::string& address, const char* flag, std::string* host,
                           int* port) {
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0 ||
      !absl::SimpleAtoi(address.substr(colon + 1), port) || *port < 0 || *port > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat("--", flag, " must be host:port, got '", address, "'"));
  }
  *host = address.substr(0, colon);
  return absl::OkStatus();
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "uavfarm-gateway --config=gateway.textproto [--grpc_address=H:P] [--http_address=H:P]\n"
      "Rate-limited, caching, cost-accounting gateway in front of LLM providers.");
  uavfarm::SetVersionFlag("uavfarm-gateway");
  absl::ParseCommandLine(argc, argv);
  uavfarm::base::InitLogFromFlags();
  if (absl::GetFlag(FLAGS_config).empty()) {
    return Fail(absl::InvalidArgumentError("--config is required"));
  }
  absl::StatusOr<uavfarm::v1::GatewayConfig> config =
      uavfarm::gateway::LoadGatewayConfig(absl::GetFlag(FLAGS_config));
  if (!config.ok()) return Fail(config.status());
  if (!absl::GetFlag(FLAGS_cache_path).empty()) {
    config->set_cache_path(absl::GetFlag(FLAGS_cache_path));
  }

  if (!absl::GetFlag(FLAGS_export_cache).empty() || !absl::GetFlag(FLAGS_import_cache).empty()) {
    if (config->cache_path().empty()) {
      return Fail(absl::InvalidArgumentError("export/import needs a cache_path"));
    }
    absl::StatusOr<std::unique_ptr<uavfarm::gateway::ResponseCache>> cache =
        uavfarm::gateway::ResponseCache::Open(config->cache_path());
    if (!cache.ok()) return Fail(cache.status());
    if (!absl::GetFlag(FLAGS_import_cache).empty()) {
      auto result = (*cache)->Import(absl::GetFlag(FLAGS_import_cache));
      if (!result.ok()) return Fail(result.status());
      std::printf("imported %lld entries, %lld already present\n",
                  static_cast<long long>(result->imported), static_cast<long long>(result->skipped));
    }
    if (!absl::GetFlag(FLAGS_export_cache).empty()) {
      auto written =
          (*cache)->Export(absl::GetFlag(FLAGS_export_cache), absl::GetFlag(FLAGS_export_sweep));
      if (!written.ok()) return Fail(written.status());
      std::printf("exported %lld entries to %s\n", static_cast<long long>(*written),
                  absl::GetFlag(FLAGS_export_cache).c_str());
    }
    return 0;
  }

  absl::StatusOr<std::string> token = BearerToken();
  if (!token.ok()) return Fail(token.status());
  GatewayServerOptions options;
  options.gateway.config = *std::move(config);
  uavfarm::synthetic::RegisterSyntheticProvider(&options.gateway.providers);
  options.grpc_address = absl::GetFlag(FLAGS_grpc_address);
  options.health_address = absl::GetFlag(FLAGS_health_address);
  options.bearer_token = *token;
  options.tls_cert_file = absl::GetFlag(FLAGS_tls_cert);
  options.tls_key_file = absl::GetFlag(FLAGS_tls_key);
  const std::string http_address = absl::GetFlag(FLAGS_http_address);
  options.http_enabled = !http_address.empty();
  if (options.http_enabled) {
    if (absl::Status s =
            SplitHostPort(http_address, "http_address", &options.http_host, &options.http_port);
        !s.ok()) {
      return Fail(s);
    }
  }

  // Block the stop signals before any thread starts, then wait for one here.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  absl::StatusOr<std::unique_ptr<GatewayServer>> server = GatewayServer::Start(std::move(options));
  if (!server.ok()) return Fail(server.status());
  uavfarm::gateway::LogLine(absl::StrCat("listening grpc=", (*server)->grpc_target(),
                                         " http_port=", (*server)->http_port()));
  int received = 0;
  sigwait(&signals, &received);
  uavfarm::gateway::LogLine(absl::StrCat("stopping on signal ", received));
  (*server)->Stop();
  return 0;
}
