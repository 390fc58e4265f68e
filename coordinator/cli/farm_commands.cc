// `uavfarm submit|watch|report|cancel`: talk to a running coordinator.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "absl/flags/declare.h"
#include "absl/flags/flag.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "base/rpc/rpc_security.h"
#include "base/rpc/status.h"
#include "coordinator/cli/commands.h"
#include "coordinator/cli/run_lookup.h"
#include "coordinator/dry_run.h"
#include "coordinator/preflight.h"
#include "coordinator/progress.h"
#include "coordinator/report.h"
#include "coordinator/spec.h"
#include "grpcpp/create_channel.h"
#include "llm_gateway/config.h"
#include "uavfarm/v1/farm.grpc.pb.h"
#include "uavfarm/v1/llm.grpc.pb.h"

ABSL_FLAG(std::string, coordinator, "127.0.0.1:7411", "Coordinator address (host:port)");
ABSL_FLAG(std::string, format, "md",
          "Output format: report md, csv, json or latex; export jsonl or inspect; eval-accuracy "
          "md, csv or json");
ABSL_FLAG(bool, watch, true, "submit: follow the sweep's progress until it ends");
ABSL_FLAG(double, watch_reconnect_s, 300,
          "submit, watch: how long to keep reconnecting to a coordinator that went away "
          "(restart) before giving up");
ABSL_FLAG(std::string, profile, "",
          "submit: gateway model profile for every role the spec leaves without one");
ABSL_FLAG(std::string, auth_token_file, "",
          "File holding the farm's bearer token (sent on every coordinator call)");
ABSL_FLAG(std::string, auth_token_env, "",
          "Name of an environment variable holding the farm's bearer token");
ABSL_FLAG(std::string, tls_ca, "", "PEM CA that signed the coordinator's certificate: use TLS");
ABSL_FLAG(bool, tls, false, "Use TLS to the coordinator (system roots unless --tls_ca)");
ABSL_FLAG(std::string, gateway, "127.0.0.1:7412",
          "submit: LLM gateway (host:port) that checks the spec's model profiles first");
ABSL_DECLARE_FLAG(bool, no_preflight);
ABSL_DECLARE_FLAG(std::string, journal);
ABSL_DECLARE_FLAG(std::string, run_root);
ABSL_DECLARE_FLAG(std::string, clgsce);
ABSL_DECLARE_FLAG(bool, dry_run);
ABSL_DECLARE_FLAG(std::string, gateway_config);

namespace uavfarm::cli {
namespace {

// A stub for the coordinator, with the farm's token and TLS when the flags ask for them;
// nullptr after printing why when they cannot be read.
std::unique_ptr<v1::Coordinator::Stub> Connect(const char* command) {
  rpc::ClientSecurity security;
  absl::StatusOr<std::string> token = rpc::ResolveBearerToken(
      absl::GetFlag(FLAGS_auth_token_env), absl::GetFlag(FLAGS_auth_token_file));
  if (!token.ok()) {
    std::fprintf(stderr, "uavfarm %s: %s\n", command, std::string(token.status().message()).c_str());
    return nullptr;
  }
  security.bearer_token = *token;
  security.tls_ca_file = absl::GetFlag(FLAGS_tls_ca);
  security.tls = absl::GetFlag(FLAGS_tls) || !security.tls_ca_file.empty();
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel =
      rpc::MakeChannel(absl::GetFlag(FLAGS_coordinator), security);
  if (!channel.ok()) {
    std::fprintf(stderr, "uavfarm %s: %s\n", command,
                 std::string(channel.status().message()).c_str());
    return nullptr;
  }
  return v1::Coordinator::NewStub(*channel);
}

// Asks the farm's gateway whether each of the spec's profiles can serve, with the token and
// TLS settings used for the coordinator.
absl::Status PreflightOverRpc(const v1::SweepSpec& spec) {
  rpc::ClientSecurity security;
  absl::StatusOr<std::string> token = rpc::ResolveBearerToken(
      absl::GetFlag(FLAGS_auth_token_env), absl::GetFlag(FLAGS_auth_token_file));
  if (!token.ok()) return token.status();
  security.bearer_token = *token;
  security.tls_ca_file = absl::GetFlag(FLAGS_tls_ca);
  security.tls = absl::GetFlag(FLAGS_tls) || !security.tls_ca_file.empty();
  const std::string address = absl::GetFlag(FLAGS_gateway);
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = rpc::MakeChannel(address, security);
  if (!channel.ok()) return channel.status();
  auto stub = v1::LlmGateway::NewStub(*channel);
  return coordinator::PreflightProfiles(spec, [&](const std::string& profile) -> absl::Status {
    v1::CheckProfilesRequest req;
    req.add_profiles(profile);
    v1::CheckProfilesResponse resp;
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(40));
    const grpc::Status s = stub->CheckProfiles(&ctx, req, &resp);
    if (!s.ok()) {
      return absl::UnavailableError(absl::StrCat(
          "cannot check profile '", profile, "': gateway at ", address, ": ", s.error_message(),
          " (--gateway ADDR names it)"));
    }
    if (resp.checks_size() != 1 || resp.checks(0).code() == 0) return absl::OkStatus();
    return rpc::StatusFromCode(resp.checks(0).code(), resp.checks(0).error());
  });
}

int Fail(const char* command, const std::string& message) {
  std::fprintf(stderr, "uavfarm %s: %s\n", command, message.c_str());
  return 1;
}

// A command line the command cannot run: exit 2, as for every command.
int Usage(const char* command, const std::string& message) {
  Fail(command, message);
  return 2;
}

int RpcFail(const char* command, const grpc::Status& s) {
  if (s.error_code() == grpc::StatusCode::UNAVAILABLE) {
    return Fail(command, absl::StrCat("coordinator at ", absl::GetFlag(FLAGS_coordinator),
                                      " is unreachable (", s.error_message(), ")"));
  }
  return Fail(command, s.error_message());
}

// Follows the sweep to its end. The sweep lives in the coordinator's journal, so a stream that
// ends while the sweep still runs (the coordinator restarted, or is briefly unreachable) is
// opened again, with backoff, for up to --watch_reconnect_s of unavailability in a row.
int Watch(v1::Coordinator::Stub* stub, const std::string& sweep_id) {
  v1::WatchSweepRequest req;
  req.set_sweep_id(sweep_id);
  coordinator::ProgressPrinter progress(stderr);
  v1::SweepStatus status, last;
  bool any = false;
  const absl::Duration patience = absl::Seconds(absl::GetFlag(FLAGS_watch_reconnect_s));
  absl::Duration backoff = absl::Milliseconds(250);
  absl::Time unavailable_since = absl::InfiniteFuture();
  while (true) {
    grpc::ClientContext ctx;
    auto stream = stub->WatchSweep(&ctx, req);
    while (stream->Read(&status)) {
      progress.Update(status);
      last = status;
      any = true;
      unavailable_since = absl::InfiniteFuture();
      backoff = absl::Milliseconds(250);
    }
    grpc::Status s = stream->Finish();
    const bool ended = s.ok() && any && last.state() != v1::SWEEP_RUNNING;
    if (ended) break;
    if (!s.ok() && s.error_code() != grpc::StatusCode::UNAVAILABLE) return RpcFail("watch", s);
    // UNAVAILABLE, or the stream closed by a coordinator shutting down mid-sweep.
    const absl::Time now = absl::Now();
    if (unavailable_since == absl::InfiniteFuture()) {
      unavailable_since = now;
      std::fprintf(stderr, "\nuavfarm watch: coordinator at %s went away; following sweep %s "
                   "again when it is back (up to %gs)\n",
                   absl::GetFlag(FLAGS_coordinator).c_str(), sweep_id.c_str(),
                   absl::ToDoubleSeconds(patience));
    } else if (now - unavailable_since > patience) {
      return RpcFail("watch", s.ok() ? grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                                    "the sweep's stream kept closing")
                                     : s);
    }
    absl::SleepFor(backoff);
    backoff = std::min(backoff * 2, absl::Seconds(5));
  }
  if (any) progress.Finish(last);
  std::fprintf(stderr, "%s", coordinator::FormatFailures(last).c_str());
  return last.state() == v1::SWEEP_DONE && last.failed() == 0 ? 0 : 1;
}

// `submit --dry_run`: the estimate, contacting neither coordinator nor gateway; prices and
// limits come from --gateway_config when given (the farm's gateway config).
int DrySubmit(const v1::SweepSpec& spec) {
  v1::GatewayConfig gateway;
  if (const std::string path = absl::GetFlag(FLAGS_gateway_config); !path.empty()) {
    absl::StatusOr<v1::GatewayConfig> config = gateway::LoadGatewayConfig(path);
    if (!config.ok()) return Fail("submit", std::string(config.status().message()));
    gateway = *std::move(config);
  }
  coordinator::EstimateOptions options;
  options.earlier_cache_path = gateway.cache_path();
  absl::StatusOr<coordinator::SweepEstimate> estimate =
      coordinator::EstimateSweep(spec, gateway, options);
  if (!estimate.ok()) return Fail("submit", std::string(estimate.status().message()));
  std::printf("%s", coordinator::FormatEstimate(*estimate).c_str());
  return 0;
}

}  // namespace

void OverrideClgsceDirectory(v1::SweepSpec* spec, const std::string& dir) {
  if (dir.empty()) return;
  for (v1::SuiteRef& suite : *spec->mutable_suites()) {
    if (suite.has_clgsce()) suite.mutable_clgsce()->set_directory(dir);
  }
  // The published prompts live in the same directory as the published tasks.
  for (v1::MethodSpec& method : *spec->mutable_methods()) {
    if (absl::StartsWith(method.prompt_pack(), "clgsce:")) method.set_prompt_pack("clgsce:" + dir);
  }
}

int RunSubmit(const Args& args) {
  if (args.size() != 1) {
    return Usage("submit",
                 "usage: uavfarm submit SPEC [--coordinator ADDR] [--gateway ADDR] [--dry_run] "
                 "[--no_preflight]");
  }
  absl::StatusOr<v1::SweepSpec> spec = coordinator::ReadSweepSpec(args[0]);
  if (!spec.ok()) return Fail("submit", std::string(spec.status().message()));
  OverrideClgsceDirectory(&*spec, absl::GetFlag(FLAGS_clgsce));
  if (const std::string profile = absl::GetFlag(FLAGS_profile); !profile.empty()) {
    if (spec->generator_profile().empty()) spec->set_generator_profile(profile);
    if (spec->evaluator_profile().empty()) spec->set_evaluator_profile(profile);
  }
  if (absl::GetFlag(FLAGS_dry_run)) return DrySubmit(*spec);
  if (!absl::GetFlag(FLAGS_no_preflight)) {
    if (absl::Status s = PreflightOverRpc(*spec); !s.ok()) {
      return Fail("submit", std::string(s.message()));
    }
  }
  auto stub = Connect("submit");
  if (!stub) return 1;
  v1::SubmitSweepRequest req;
  *req.mutable_spec() = *spec;
  v1::SubmitSweepResponse resp;
  grpc::ClientContext ctx;
  grpc::Status s = stub->SubmitSweep(&ctx, req, &resp);
  if (!s.ok()) return RpcFail("submit", s);
  std::printf("%s\n", resp.sweep_id().c_str());
  std::fflush(stdout);
  std::fprintf(stderr, "sweep %s: %d episodes\n", resp.sweep_id().c_str(), resp.episodes());
  return absl::GetFlag(FLAGS_watch) ? Watch(stub.get(), resp.sweep_id()) : 0;
}

int RunWatch(const Args& args) {
  if (args.size() != 1) return Usage("watch", "usage: uavfarm watch SWEEP_ID [--coordinator ADDR]");
  auto stub = Connect("watch");
  if (!stub) return 1;
  return Watch(stub.get(), args[0]);
}

// The report of a run read from its journal, no coordinator needed: the one the finisher stored
// when the sweep ended, else (a sweep still running, or stopped) one built from the results so far.
int ReportFromJournal(const std::string& run) {
  absl::StatusOr<OpenedRun> opened =
      OpenRun(run, absl::GetFlag(FLAGS_journal), absl::GetFlag(FLAGS_run_root));
  if (!opened.ok()) return Fail("report", std::string(opened.status().message()));
  const coordinator::SweepRow& row = opened->sweeps.back();
  const std::string format = absl::GetFlag(FLAGS_format);
  if (absl::StatusOr<std::string> stored = opened->journal->GetReport(row.sweep_id, format);
      stored.ok()) {
    std::fwrite(stored->data(), 1, stored->size(), stdout);
    return 0;
  }
  absl::StatusOr<std::vector<v1::EpisodeSpec>> episodes = opened->journal->Episodes(row.sweep_id);
  absl::StatusOr<std::vector<v1::EpisodeResult>> results = opened->journal->Results(row.sweep_id);
  if (!episodes.ok()) return Fail("report", std::string(episodes.status().message()));
  if (!results.ok()) return Fail("report", std::string(results.status().message()));
  absl::StatusOr<coordinator::Report> report =
      coordinator::BuildReport(row.spec, row.sweep_id, *episodes, *results);
  if (!report.ok()) return Fail("report", std::string(report.status().message()));
  absl::StatusOr<std::string> text = coordinator::RenderReport(*report, format);
  if (!text.ok()) return Fail("report", std::string(text.status().message()));
  std::fprintf(stderr, "uavfarm report: sweep %s has not finished: %zu of %zu episodes so far\n",
               row.sweep_id.c_str(), results->size(), episodes->size());
  std::fwrite(text->data(), 1, text->size(), stdout);
  return 0;
}

int RunReport(const Args& args) {
  if (args.size() != 1) {
    return Usage("report", "usage: uavfarm report RUN_DIR|JOURNAL|SWEEP_ID [--format md|csv|json|latex]");
  }
  if (const std::string format = absl::GetFlag(FLAGS_format);
      format != "md" && format != "csv" && format != "json" && format != "latex") {
    return Usage("report",
                 absl::StrCat("--format must be md, csv, json or latex, not '", format, "'"));
  }
  // A run directory or journal file is read offline; a sweep id asks the coordinator, and the
  // journals under --run_root when no coordinator answers.
  std::error_code ec;
  if (std::filesystem::exists(args[0], ec) || !absl::GetFlag(FLAGS_journal).empty()) {
    return ReportFromJournal(args[0]);
  }
  auto stub = Connect("report");
  if (!stub) return 1;
  v1::GetReportRequest req;
  req.set_sweep_id(args[0]);
  req.set_format(absl::GetFlag(FLAGS_format));
  v1::GetReportResponse resp;
  grpc::ClientContext ctx;
  grpc::Status s = stub->GetReport(&ctx, req, &resp);
  if (s.error_code() == grpc::StatusCode::UNAVAILABLE) return ReportFromJournal(args[0]);
  if (!s.ok()) return RpcFail("report", s);
  std::fwrite(resp.content().data(), 1, resp.content().size(), stdout);
  return 0;
}

int RunCancel(const Args& args) {
  if (args.size() != 1) return Usage("cancel", "usage: uavfarm cancel SWEEP_ID [--coordinator ADDR]");
  auto stub = Connect("cancel");
  if (!stub) return 1;
  v1::CancelSweepRequest req;
  req.set_sweep_id(args[0]);
  v1::CancelSweepResponse resp;
  grpc::ClientContext ctx;
  grpc::Status s = stub->CancelSweep(&ctx, req, &resp);
  if (!s.ok()) return RpcFail("cancel", s);
  std::printf("cancelled %d pending episodes of %s\n", resp.cancelled(), args[0].c_str());
  return 0;
}

int RunResume(const Args& args) {
  if (args.size() != 1) {
    return Usage("resume", "usage: uavfarm resume SWEEP_ID [--coordinator ADDR] [--watch=false]");
  }
  auto stub = Connect("resume");
  if (!stub) return 1;
  v1::ResumeSweepRequest req;
  req.set_sweep_id(args[0]);
  v1::ResumeSweepResponse resp;
  grpc::ClientContext ctx;
  grpc::Status s = stub->ResumeSweep(&ctx, req, &resp);
  if (!s.ok()) return RpcFail("resume", s);
  std::printf("resumed %d cancelled episodes of %s\n", resp.resumed(), args[0].c_str());
  std::fflush(stdout);
  return absl::GetFlag(FLAGS_watch) ? Watch(stub.get(), args[0]) : 0;
}

}  // namespace uavfarm::cli
