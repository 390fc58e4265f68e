#include "coordinator/embedded.h"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <memory>
#include <thread>
#include <vector>

#include "absl/strings/cord.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/notification.h"
#include "base/rpc/status.h"
#include "coordinator/finisher.h"
#include "coordinator/planner.h"
#include "coordinator/preflight.h"
#include "coordinator/progress.h"
#include "coordinator/run_dir.h"
#include "coordinator/server.h"
#include "grpcpp/create_channel.h"
#include "llm_gateway/limiter.h"
#include "llm_gateway/log.h"
#include "llm_gateway/providers/synthetic/synthetic_provider.h"
#include "llm_gateway/retry.h"
#include "llm_gateway/server.h"
#include "sim_worker/episode/closed_loop.h"
#include "sim_worker/episode/llm_client.h"
#include "sim_worker/episode/loop_policy.h"
#include "sim_worker/observe/render.h"
#include "sim_worker/worker/pull_loop.h"

namespace uavfarm::coordinator {
namespace {

constexpr char kSyntheticProfile[] = "synthetic";
constexpr char kEmbeddedWorker[] = "embedded";

v1::GatewayConfig SyntheticGateway() {
  v1::GatewayConfig config;
  v1::ModelProfile* p = config.add_profiles();
  p->set_name(kSyntheticProfile);
  p->set_provider("synthetic");
  p->set_model("synthetic-error-model");
  // The synthetic provider answers in-process; limits only need to stay out of the way.
  p->set_rpm(1e9);
  p->set_tpm(1e12);
  p->set_max_concurrency(64);
  return config;
}

// The workers' calls go straight to the coordinator's service: same handlers, same journal
// transactions and status codes, without the two thread hand-offs an RPC costs (they left
// each CPU of a two-worker run about a tenth idle; docs/performance.md). The handlers do not
// read their ServerContext, so a fresh one stands in for the call's.
class InProcessCoordinatorLink final : public worker::CoordinatorLink {
 public:
  explicit InProcessCoordinatorLink(CoordinatorService* service) : service_(service) {}

  grpc::Status LeaseEpisodes(const v1::LeaseEpisodesRequest& request,
                             v1::LeaseEpisodesResponse* response, absl::Duration) override {
    grpc::ServerContext context;
    return service_->LeaseEpisodes(&context, &request, response);
  }
  grpc::Status ReportEpisode(const v1::ReportEpisodeRequest& request,
                             v1::ReportEpisodeResponse* response, absl::Duration) override {
    grpc::ServerContext context;
    return service_->ReportEpisode(&context, &request, response);
  }
  grpc::Status Heartbeat(const v1::HeartbeatRequest& request, v1::HeartbeatResponse* response,
                         absl::Duration) override {
    grpc::ServerContext context;
    return service_->Heartbeat(&context, &request, response);
  }

 private:
  CoordinatorService* service_;
};

// The checks SubmitSweep makes, run before the directory, log or cache exist: a spec refused
// there would otherwise leave them behind (in the run root itself for an empty name).
absl::Status CheckBeforeRunDir(const v1::SweepSpec& spec, const v1::GatewayConfig& gateway_config,
                               int64_t max_episodes) {
  absl::StatusOr<LoadedSweep> loaded = LoadSweep(spec, LocalSpecContext(gateway_config));
  if (!loaded.ok()) return loaded.status();
  absl::StatusOr<std::vector<v1::EpisodeSpec>> planned =
      PlanEpisodes(*loaded, SweepIdFor(spec), max_episodes);
  return planned.status();
}

// The gateway logs a line per call; in one process that would bury the progress bar, so while
// this lives the lines go to a file (the run's gateway.log) instead.
class GatewayLogToFile {
 public:
  explicit GatewayLogToFile(const std::string& path) {
    auto log = std::make_shared<std::ofstream>(path, std::ios::app);
    auto log_mu = std::make_shared<std::mutex>();
    previous_ = gateway::SetLogSink([log, log_mu](absl::string_view line) {
      std::lock_guard<std::mutex> lock(*log_mu);
      *log << line << '\n';
    });
  }
  ~GatewayLogToFile() { gateway::SetLogSink(std::move(previous_)); }
  GatewayLogToFile(const GatewayLogToFile&) = delete;
  GatewayLogToFile& operator=(const GatewayLogToFile&) = delete;

 private:
  gateway::LogSink previous_;
};

// The gateway, the only holder of provider keys, as threads of this process; its cache is the
// run's unless the config names one. With `preflight`, every profile the spec uses has answered
// a check before this returns.
absl::StatusOr<std::unique_ptr<gateway::GatewayServer>> StartGateway(
    const v1::SweepSpec& spec, const v1::GatewayConfig& gateway_config,
    const std::string& run_dir, bool preflight) {
  gateway::GatewayServerOptions gw;
  gw.gateway.config = gateway_config;
  synthetic::RegisterSyntheticProvider(&gw.gateway.providers);
  if (gw.gateway.config.cache_path().empty()) {
    gw.gateway.config.set_cache_path(absl::StrCat(run_dir, "/llm-cache.sqlite"));
  }
  gw.http_enabled = false;
  absl::StatusOr<std::unique_ptr<gateway::GatewayServer>> gateway =
      gateway::GatewayServer::Start(std::move(gw));
  if (!gateway.ok()) return gateway.status();
  if (preflight) {
    gateway::Gateway* core = &(*gateway)->gateway();
    if (absl::Status s = PreflightProfiles(
            spec,
            [core](const std::string& profile) {
              return core->CheckProfile(profile, absl::Now() + absl::Seconds(30));
            });
        !s.ok()) {
      return s;
    }
  }
  return gateway;
}

absl::StatusOr<std::unique_ptr<CoordinatorServer>> StartCoordinator(
    const std::string& run_dir, const EmbeddedOptions& options,
    const v1::GatewayConfig& served_gateway) {
  CoordinatorOptions copts;
  copts.lease_ttl = options.lease_ttl;
  copts.max_episodes_per_sweep = options.max_episodes;
  copts.max_open_sweeps = 0;  // The run's journal holds its one sweep.
  copts.context = LocalSpecContext(served_gateway);
  copts.finisher = MakeReportFinisher(options.run_root);
  return CoordinatorServer::Start(absl::StrCat(run_dir, "/journal.db"), "127.0.0.1:0", copts);
}

// A journal that cannot be written is said as such, with what to do, wherever it shows:
// `status` is returned unchanged only while the journal's storage is sound.
absl::Status WithStorageAdvice(Journal* journal, absl::Status status) {
  absl::Status storage = journal->StorageError();
  if (storage.ok()) return status;
  return absl::Status(
      storage.code(),
      absl::StrCat(storage.message(),
                   ". The run stopped; every result committed before is kept. Free space "
                   "(or fix the storage) and rerun the same command to resume."));
}

// Returns the sweep's id.
absl::StatusOr<std::string> SubmitSweep(v1::Coordinator::Stub* stub, const v1::SweepSpec& spec) {
  v1::SubmitSweepRequest req;
  *req.mutable_spec() = spec;
  v1::SubmitSweepResponse resp;
  grpc::ClientContext ctx;
  grpc::Status s = stub->SubmitSweep(&ctx, req, &resp);
  if (!s.ok()) return rpc::FromGrpcStatus(s);
  return resp.sweep_id();
}

// The episode runner of the pull loop, calling the gateway of this process directly.
std::unique_ptr<episode::ClosedLoopRunner> MakeInProcessRunner(
    gateway::Gateway* core, std::shared_ptr<episode::CpuSlots> cpu,
    std::shared_ptr<worker::InFlightWindow> window) {
  episode::RunnerOptions ropts;
  ropts.worker_id = kEmbeddedWorker;
  ropts.llm.on_response = worker::WindowObserver(window, cpu);
  // The synthetic model computes its replies on these cores: those calls keep their slot.
  ropts.llm.computes_locally = [core](const v1::CompleteRequest& request) {
    return core->ComputesLocally(request.profile());
  };
  return std::make_unique<episode::ClosedLoopRunner>(
      [core](const v1::CompleteRequest& request,
             absl::Time deadline) -> absl::StatusOr<v1::CompleteResponse> {
        absl::StatusOr<v1::CompleteResponse> reply = core->Complete(request, deadline);
        if (!reply.ok() && gateway::IsAdmissionQueueFull(reply.status())) {
          // The runner waits and retries a full queue, as it does over RPC.
          absl::Status busy = reply.status();
          const absl::Duration wait =
              gateway::RetryAfterOf(busy).value_or(absl::ZeroDuration());
          busy.SetPayload(episode::kGatewayBusyPayload,
                          absl::Cord(std::to_string(absl::ToInt64Milliseconds(wait))));
          return busy;
        }
        return reply;
      },
      ropts);
}

// How a watch of the sweep ended.
struct WatchEnd {
  grpc::Status stream;          // The watch stream's own end.
  bool interrupted = false;     // EmbeddedOptions::interrupted said so.
  absl::Status storage_error;   // The journal stopped taking writes.
};

// Follows the sweep to its end, printing progress; `result->status` is the last status seen.
// An interruption or a storage error ends the watch early; the stream's Read is the only place
// this thread waits. A journal that cannot be written would otherwise leave the workers
// retrying their reports forever and the run stuck at its last count.
WatchEnd WatchToEnd(v1::Coordinator::Stub* stub, Journal* journal,
                    const EmbeddedOptions& options, EmbeddedResult* result) {
  grpc::ClientContext ctx;
  v1::WatchSweepRequest req;
  req.set_sweep_id(result->sweep_id);
  auto stream = stub->WatchSweep(&ctx, req);
  std::unique_ptr<ProgressPrinter> progress;
  if (options.progress) progress = std::make_unique<ProgressPrinter>(options.progress);
  absl::Notification watch_ended;
  std::atomic<bool> interrupted{false};
  absl::Status storage_error;  // Written by interrupt_thread, read after joining it.
  std::thread interrupt_thread([&] {
    while (!watch_ended.WaitForNotificationWithTimeout(absl::Milliseconds(50))) {
      if (options.interrupted && options.interrupted()) {
        interrupted = true;
        ctx.TryCancel();
        return;
      }
      if (absl::Status s = journal->StorageError(); !s.ok()) {
        storage_error = s;
        ctx.TryCancel();
        return;
      }
    }
  });
  v1::SweepStatus status;
  while (stream->Read(&status)) {
    if (progress) progress->Update(status);
    result->status = status;
  }
  WatchEnd end;
  end.stream = stream->Finish();
  watch_ended.Notify();
  interrupt_thread.join();
  if (progress) progress->Finish(result->status);
  end.interrupted = interrupted;
  end.storage_error = storage_error;
  return end;
}

// Sets `result->status` to the sweep's status now.
absl::Status RefreshSweepStatus(v1::Coordinator::Stub* stub, EmbeddedResult* result) {
  v1::GetSweepRequest get;
  get.set_sweep_id(result->sweep_id);
  grpc::ClientContext get_ctx;
  if (grpc::Status g = stub->GetSweep(&get_ctx, get, &result->status); !g.ok()) {
    return absl::InternalError(absl::StrCat("sweep status: ", g.error_message()));
  }
  return absl::OkStatus();
}

absl::Status FetchReport(v1::Coordinator::Stub* stub, EmbeddedResult* result) {
  v1::GetReportRequest req;
  req.set_sweep_id(result->sweep_id);
  v1::GetReportResponse resp;
  grpc::ClientContext ctx;
  grpc::Status s = stub->GetReport(&ctx, req, &resp);
  if (!s.ok()) return absl::InternalError(absl::StrCat("report: ", s.error_message()));
  result->report_md = resp.content();
  result->synthetic = resp.synthetic();
  return absl::OkStatus();
}

}  // namespace

SpecContext LocalSpecContext(const v1::GatewayConfig& gateway) {
  SpecContext context;
  for (const v1::ModelProfile& p : gateway.profiles()) context.profiles.push_back(p.name());
  context.observation_formats = observe::RendererNames();
  context.policies = episode::LoopPolicyNames();
  return context;
}

v1::SweepSpec PrepareSpec(v1::SweepSpec spec, const EmbeddedOptions& options) {
  if (options.gateway.profiles().empty()) {
    spec.set_generator_profile(kSyntheticProfile);
    spec.set_evaluator_profile(kSyntheticProfile);
    for (v1::MethodSpec& m : *spec.mutable_methods()) {
      m.clear_generator_profile();
      m.clear_evaluator_profile();
    }
  }
  return spec;
}

absl::StatusOr<EmbeddedResult> RunEmbedded(const v1::SweepSpec& input,
                                           const EmbeddedOptions& options) {
  const v1::SweepSpec spec = PrepareSpec(input, options);
  EmbeddedResult result;
  const v1::GatewayConfig gateway_config =
      options.gateway.profiles().empty() ? SyntheticGateway() : options.gateway;
  if (absl::Status s = CheckBeforeRunDir(spec, gateway_config, options.max_episodes); !s.ok()) {
    return s;
  }
  result.run_dir = absl::StrCat(options.run_root, "/", spec.name());
  // Before anything else touches the directory: it must hold no other spec's run.
  if (absl::Status s = ClaimRunDir(result.run_dir, spec, options.replace); !s.ok()) return s;
  GatewayLogToFile gateway_log(absl::StrCat(result.run_dir, "/gateway.log"));

  absl::StatusOr<std::unique_ptr<gateway::GatewayServer>> gateway =
      StartGateway(spec, gateway_config, result.run_dir, options.preflight);
  if (!gateway.ok()) return gateway.status();
  absl::StatusOr<std::unique_ptr<CoordinatorServer>> coordinator =
      StartCoordinator(result.run_dir, options, (*gateway)->gateway().config());
  if (!coordinator.ok()) return coordinator.status();
  // Leases held by this run's worker are a dead earlier run's (killed, or stopped before it
  // could hand them back): nobody else uses this journal, so they are reclaimed now.
  Journal* const journal = (*coordinator)->journal();
  if (absl::StatusOr<int> n = journal->ReleaseLeases(kEmbeddedWorker); !n.ok()) {
    return WithStorageAdvice(journal, n.status());
  }

  auto stub = v1::Coordinator::NewStub((*coordinator)->InProcessChannel());
  absl::StatusOr<std::string> sweep_id = SubmitSweep(stub.get(), spec);
  if (!sweep_id.ok()) return WithStorageAdvice(journal, sweep_id.status());
  result.sweep_id = *sweep_id;

  // One pull loop: episodes in flight sized by what the gateway admits, computing on one CPU
  // slot per core (or --workers).
  auto cpu = std::make_shared<episode::CpuSlots>(options.workers);
  auto window = std::make_shared<worker::InFlightWindow>(
      cpu->slots(), options.max_in_flight > 0 ? options.max_in_flight
                                               : worker::InFlightWindow::kDefaultMax);
  std::unique_ptr<episode::ClosedLoopRunner> runner =
      MakeInProcessRunner(&(*gateway)->gateway(), cpu, window);
  auto link = std::make_shared<InProcessCoordinatorLink>((*coordinator)->service());
  worker::PullLoopOptions wopts;
  wopts.worker_id = kEmbeddedWorker;
  wopts.idle_poll = absl::Milliseconds(50);
  wopts.cpu = cpu;
  wopts.window = window;
  worker::PullLoop loop(link, runner.get(), wopts);
  std::thread loop_thread([&loop] { loop.Run(); });

  const WatchEnd watch = WatchToEnd(stub.get(), journal, options, &result);
  loop.Stop();
  loop_thread.join();
  if (!watch.storage_error.ok()) {
    // What was committed stays; the leases in flight go back if the storage still takes a
    // write, else the next run reclaims them at start.
    (void)journal->ReleaseLeases(kEmbeddedWorker);
    (*coordinator)->Shutdown();
    (*gateway)->Stop();
    return WithStorageAdvice(journal, watch.storage_error);
  }
  if (watch.interrupted) {
    // The loop has cancelled its episodes and joined them; their leases go back now, so
    // the journal holds only finished results and a rerun starts at once.
    absl::StatusOr<int> released = journal->ReleaseLeases(kEmbeddedWorker);
    if (!released.ok()) return released.status();
    if (absl::Status s = RefreshSweepStatus(stub.get(), &result); !s.ok()) return s;
    // A sweep that ended as the signal came is reported like any other.
    result.interrupted = result.status.state() == v1::SWEEP_RUNNING;
    if (result.interrupted) {
      (*coordinator)->Shutdown();
      (*gateway)->Stop();
      return result;
    }
  } else if (!watch.stream.ok()) {
    return absl::InternalError(absl::StrCat("watch: ", watch.stream.error_message()));
  }

  if (absl::Status s = FetchReport(stub.get(), &result); !s.ok()) return s;
  (*coordinator)->Shutdown();
  (*gateway)->Stop();
  return result;
}

}  // namespace uavfarm::coordinator
