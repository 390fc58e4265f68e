// `uavfarm run SPEC`: the whole farm in one process (gateway, coordinator, workers).
#include <signal.h>

#include <csignal>
#include <cstdio>
#include <string>

#include "absl/flags/declare.h"
#include "absl/flags/flag.h"
#include "coordinator/cli/commands.h"
#include "coordinator/dry_run.h"
#include "coordinator/embedded.h"
#include "coordinator/progress.h"
#include "coordinator/spec.h"
#include "llm_gateway/config.h"

ABSL_FLAG(int, workers, 0, "run, plan --synthetic: episodes computing at once (0 = one per core)");
ABSL_FLAG(bool, no_preflight, false,
          "run, submit: skip the check that every model profile the spec uses can serve");
ABSL_FLAG(int, max_in_flight, 0,
          "run: most episodes in flight (0 = as many as the gateway admits, up to 1024); "
          "episodes waiting on the LLM use no CPU");
ABSL_FLAG(std::string, gateway_config, "",
          "run: gateway config (textproto GatewayConfig); empty = the synthetic LLM. submit "
          "--dry_run: the farm gateway's config, for prices and limits");
ABSL_FLAG(std::string, run_root, "runs",
          "runs live in RUN_ROOT/<spec name>/ (run writes there; the others look sweep ids up "
          "there)");
ABSL_FLAG(bool, replace, false,
          "run: delete the run in RUN_ROOT/<spec name>/ (journal, reply cache, report) and start "
          "afresh; without it a run of another spec there is refused");
ABSL_FLAG(bool, dry_run, false,
          "run, submit: print the sweep's episodes, expected LLM calls, tokens, USD and wall time "
          "per model profile (estimated on the synthetic LLM) and exit without calling any "
          "provider");
ABSL_FLAG(int64_t, max_episodes, uavfarm::coordinator::kDefaultMaxEpisodesPerSweep,
          "run, plan --synthetic: refuse a spec that expands to more episodes than this, before "
          "anything is "
          "written");
ABSL_DECLARE_FLAG(std::string, clgsce);

namespace uavfarm::cli {
namespace {

// The stop signal received (SIGINT, SIGTERM), 0 = none. Set from the handler, polled by the run.
volatile std::sig_atomic_t stop_signal = 0;

void OnStopSignal(int signo) { stop_signal = signo; }

// Until destroyed, SIGINT and SIGTERM ask the run to stop; a second one ends the process at
// once (the handler resets itself).
class StopSignals {
 public:
  StopSignals() {
    struct sigaction action {};
    action.sa_handler = OnStopSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

}  // namespace

int RunRun(const Args& args) {
  if (args.size() != 1) {
    std::fprintf(stderr,
                 "usage: uavfarm run SPEC [--gateway_config FILE] [--dry_run] [--no_preflight] "
                 "[--workers N] [--max_in_flight N] [--run_root DIR] [--replace] [--max_episodes N]\n");
    return 2;
  }
  absl::StatusOr<v1::SweepSpec> spec = coordinator::ReadSweepSpec(args[0]);
  if (!spec.ok()) {
    std::fprintf(stderr, "uavfarm run: %s\n", std::string(spec.status().message()).c_str());
    return 1;
  }
  OverrideClgsceDirectory(&*spec, absl::GetFlag(FLAGS_clgsce));
  coordinator::EmbeddedOptions options;
  options.workers = absl::GetFlag(FLAGS_workers);
  options.max_in_flight = absl::GetFlag(FLAGS_max_in_flight);
  options.preflight = !absl::GetFlag(FLAGS_no_preflight);
  options.run_root = absl::GetFlag(FLAGS_run_root);
  options.replace = absl::GetFlag(FLAGS_replace);
  options.max_episodes = absl::GetFlag(FLAGS_max_episodes);
  if (!absl::GetFlag(FLAGS_gateway_config).empty()) {
    absl::StatusOr<v1::GatewayConfig> config =
        gateway::LoadGatewayConfig(absl::GetFlag(FLAGS_gateway_config));
    if (!config.ok()) {
      std::fprintf(stderr, "uavfarm run: %s\n", std::string(config.status().message()).c_str());
      return 1;
    }
    options.gateway = *std::move(config);
  } else if (!absl::GetFlag(FLAGS_dry_run)) {
    std::printf("SYNTHETIC LLM: no model profile configured (--gateway_config), so every LLM "
                "call goes to the synthetic error model; results are a test of the farm, not "
                "evidence about a language model.\n");
    std::fflush(stdout);
  }
  if (absl::GetFlag(FLAGS_dry_run)) {
    absl::StatusOr<coordinator::SweepEstimate> estimate =
        coordinator::EstimateEmbeddedRun(*spec, options);
    if (!estimate.ok()) {
      std::fprintf(stderr, "uavfarm run: %s\n", std::string(estimate.status().message()).c_str());
      return 1;
    }
    std::printf("%s", coordinator::FormatEstimate(*estimate).c_str());
    return 0;
  }
  StopSignals stop_signals;
  options.interrupted = [] { return stop_signal != 0; };
  absl::StatusOr<coordinator::EmbeddedResult> result = coordinator::RunEmbedded(*spec, options);
  if (!result.ok()) {
    std::fprintf(stderr, "uavfarm run: %s\n", std::string(result.status().message()).c_str());
    return 1;
  }
  if (result->interrupted) {
    const int signo = stop_signal;
    std::fprintf(stderr,
                 "uavfarm run: interrupted (%s): %d of %d episodes are done and kept in "
                 "%s/journal.db; the episodes in flight were handed back. To resume, rerun the "
                 "same command.\n",
                 signo == SIGTERM ? "SIGTERM" : "SIGINT",
                 result->status.done() + result->status.failed(), result->status.total(),
                 result->run_dir.c_str());
    return 128 + signo;
  }
  std::printf("%s", result->report_md.c_str());
  std::printf("\nsweep %s: %d done, %d failed; report in %s/report/\n", result->sweep_id.c_str(),
              result->status.done(), result->status.failed(), result->run_dir.c_str());
  std::fflush(stdout);
  // A sweep whose episodes failed is not a success, however complete its report looks.
  std::fprintf(stderr, "%s", coordinator::FormatFailures(result->status).c_str());
  return result->status.state() == v1::SWEEP_DONE && result->status.failed() == 0 ? 0 : 1;
}

}  // namespace uavfarm::cli
