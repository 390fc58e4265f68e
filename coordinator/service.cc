#include "coordinator/service.h"

#include <algorithm>
#include <cstdio>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "base/log.h"
#include "base/rpc/status.h"
#include "coordinator/planner.h"

namespace uavfarm::coordinator {

CoordinatorService::CoordinatorService(Journal* journal, CoordinatorOptions options)
    : journal_(journal), options_(std::move(options)) {
  if (!options_.now) options_.now = absl::Now;
}

grpc::Status CoordinatorService::SubmitSweep(grpc::ServerContext*,
                                             const v1::SubmitSweepRequest* request,
                                             v1::SubmitSweepResponse* response) {
  const size_t spec_bytes = request->spec().ByteSizeLong();
  if (options_.max_spec_bytes > 0 && static_cast<int64_t>(spec_bytes) > options_.max_spec_bytes) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        absl::StrCat("the spec is ", spec_bytes, " bytes, above the bound of ",
                                     options_.max_spec_bytes, " bytes per spec"));
  }
  absl::StatusOr<LoadedSweep> loaded = LoadSweep(request->spec(), options_.context);
  if (!loaded.ok()) return rpc::ToGrpcStatus(loaded.status());
  const std::string sweep_id = SweepIdFor(request->spec());
  // A sweep already journalled resumes, so only a new one counts against the open sweeps.
  if (options_.max_open_sweeps > 0 && !journal_->GetSweep(sweep_id).ok()) {
    absl::StatusOr<std::vector<SweepRow>> sweeps = journal_->ListSweeps();
    if (!sweeps.ok()) return rpc::ToGrpcStatus(sweeps.status());
    int open = 0;
    for (const SweepRow& row : *sweeps) open += row.state == v1::SWEEP_RUNNING ? 1 : 0;
    if (open >= options_.max_open_sweeps) {
      return grpc::Status(
          grpc::StatusCode::RESOURCE_EXHAUSTED,
          absl::StrCat(open, " sweeps are running, the bound of open sweeps is ",
                       options_.max_open_sweeps, "; wait for one to finish or cancel one"));
    }
  }
  const int64_t max_episodes = options_.max_episodes_per_sweep > 0
                                   ? options_.max_episodes_per_sweep
                                   : kDefaultMaxEpisodesPerSweep;
  absl::StatusOr<std::vector<v1::EpisodeSpec>> episodes =
      PlanEpisodes(*loaded, sweep_id, max_episodes);
  if (!episodes.ok()) return rpc::ToGrpcStatus(episodes.status());
  absl::Status created =
      journal_->CreateSweep(sweep_id, request->spec(), *episodes, options_.now());
  if (!created.ok() && created.code() != absl::StatusCode::kAlreadyExists) {
    return rpc::ToGrpcStatus(created);
  }
  response->set_sweep_id(sweep_id);
  response->set_episodes(static_cast<int>(episodes->size()));
  return grpc::Status::OK;
}

absl::StatusOr<v1::SweepStatus> CoordinatorService::Status(const std::string& sweep_id) {
  absl::StatusOr<SweepRow> row = journal_->GetSweep(sweep_id);
  if (!row.ok()) return row.status();
  absl::StatusOr<SweepCounts> counts = journal_->Counts(sweep_id);
  if (!counts.ok()) return counts.status();
  v1::SweepStatus s;
  s.set_sweep_id(sweep_id);
  s.set_name(row->spec.name());
  s.set_state(row->state);
  s.set_total(counts->total);
  s.set_done(counts->done);
  s.set_failed(counts->failed);
  s.set_running(counts->running);
  if (counts->failed > 0) {
    absl::StatusOr<std::vector<std::pair<std::string, int>>> failures =
        journal_->FailureCounts(sweep_id);
    if (!failures.ok()) return failures.status();
    for (const auto& [reason, n] : *failures) {
      v1::FailureCount* f = s.add_failures();
      f->set_reason(reason);
      f->set_episodes(n);
    }
  }
  const absl::Time now = options_.now();
  const absl::Time end = row->finished_at > absl::UnixEpoch() ? row->finished_at : now;
  s.set_elapsed_s(absl::ToDoubleSeconds(end - row->submitted_at));
  absl::MutexLock lock(&mu_);
  const Tally* tally = TallyFor(sweep_id);
  s.set_llm_calls(tally->usage.calls);
  s.set_tokens(tally->usage.tokens);
  s.set_cost_usd(tally->usage.cost_usd);
  int finished_here = 0;
  for (const auto& [worker, stats] : tally->worker_done) {
    finished_here += stats.first;
    const double minutes = std::max(1e-9, absl::ToDoubleMinutes(now - stats.second));
    (*s.mutable_worker_rates())[worker] = stats.first / minutes;
  }
  // ETA from the throughput seen by this coordinator process (a restart starts afresh).
  const int remaining = counts->pending + counts->running;
  if (finished_here > 0 && remaining > 0) {
    absl::Time first = now;
    for (const auto& [worker, stats] : tally->worker_done) first = std::min(first, stats.second);
    const double rate = finished_here / std::max(1e-9, absl::ToDoubleSeconds(now - first));
    s.set_eta_s(remaining / rate);
  }
  return s;
}

CoordinatorService::Tally* CoordinatorService::TallyFor(const std::string& sweep_id) {
  auto it = tallies_.find(sweep_id);
  if (it != tallies_.end()) return &it->second;
  Tally& tally = tallies_[sweep_id];
  absl::StatusOr<std::vector<v1::EpisodeResult>> results = journal_->Results(sweep_id);
  if (results.ok()) {
    for (const v1::EpisodeResult& r : *results) {
      if (tally.counted.insert(r.episode_id()).second) tally.usage.Add(r);
    }
  }
  return &tally;
}

void CoordinatorService::AddToTally(Tally* tally, const v1::EpisodeResult& result,
                                    absl::Time now) {
  if (tally->counted.insert(result.episode_id()).second) tally->usage.Add(result);
  auto [entry, inserted] = tally->worker_done.try_emplace(result.worker_id(), 0, now);
  ++entry->second.first;
}

grpc::Status CoordinatorService::GetSweep(grpc::ServerContext*,
                                          const v1::GetSweepRequest* request,
                                          v1::SweepStatus* response) {
  absl::StatusOr<v1::SweepStatus> s = Status(request->sweep_id());
  if (!s.ok()) return rpc::ToGrpcStatus(s.status());
  *response = *std::move(s);
  return grpc::Status::OK;
}

grpc::Status CoordinatorService::WatchSweep(grpc::ServerContext* context,
                                            const v1::WatchSweepRequest* request,
                                            grpc::ServerWriter<v1::SweepStatus>* writer) {
  std::string last;
  while (!context->IsCancelled() && !shutting_down_) {
    int64_t seen;
    {
      absl::MutexLock lock(&state_mu_);
      seen = state_changes_;
    }
    absl::StatusOr<v1::SweepStatus> s = Status(request->sweep_id());
    if (!s.ok()) return rpc::ToGrpcStatus(s.status());
    const std::string bytes = s->SerializeAsString();
    if (bytes != last) {
      if (!writer->Write(*s)) return grpc::Status::OK;
      last = bytes;
    }
    if (s->state() != v1::SWEEP_RUNNING) return grpc::Status::OK;
    // Progress every interval, but the end of a sweep at once: a client waiting for the
    // report should not wait for the next tick.
    absl::MutexLock lock(&state_mu_);
    const absl::Time next = absl::Now() + options_.watch_interval;
    while (state_changes_ == seen && !shutting_down_ && absl::Now() < next) {
      state_changed_.WaitWithDeadline(&state_mu_, next);
    }
  }
  return grpc::Status(grpc::StatusCode::CANCELLED, "watch ended");
}

grpc::Status CoordinatorService::CancelSweep(grpc::ServerContext*,
                                             const v1::CancelSweepRequest* request,
                                             v1::CancelSweepResponse* response) {
  absl::StatusOr<int> n = journal_->Cancel(request->sweep_id(), options_.now());
  if (!n.ok()) return rpc::ToGrpcStatus(n.status());
  NoteSweepStateChanged();
  response->set_cancelled(*n);
  return grpc::Status::OK;
}

grpc::Status CoordinatorService::ResumeSweep(grpc::ServerContext*,
                                             const v1::ResumeSweepRequest* request,
                                             v1::ResumeSweepResponse* response) {
  absl::StatusOr<int> n = journal_->Resume(request->sweep_id());
  if (!n.ok()) return rpc::ToGrpcStatus(n.status());
  NoteSweepStateChanged();
  response->set_resumed(*n);
  // A resumed sweep whose every episode had already ended is complete as it stands.
  if (absl::Status s = MaybeFinish(request->sweep_id()); !s.ok()) return rpc::ToGrpcStatus(s);
  return grpc::Status::OK;
}

grpc::Status CoordinatorService::LeaseEpisodes(grpc::ServerContext*,
                                               const v1::LeaseEpisodesRequest* request,
                                               v1::LeaseEpisodesResponse* response) {
  if (request->worker_id().empty()) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "worker_id must not be empty");
  }
  const int max = std::clamp(request->max_episodes(), 1, 64);
  absl::StatusOr<std::vector<LeaseRow>> leases =
      journal_->Lease(request->worker_id(), max, options_.now(), options_.lease_ttl);
  if (!leases.ok()) return rpc::ToGrpcStatus(leases.status());
  if (leases->empty()) FinishIdleSweeps();
  for (LeaseRow& row : *leases) {
    base::LogVerbose("coordinator", "episode leased",
                     {{"sweep", row.episode.sweep_id()},
                      {"episode", row.episode.episode_id()},
                      {"worker", request->worker_id()},
                      {"lease", row.lease_id}});
    v1::Lease* lease = response->add_leases();
    lease->set_lease_id(row.lease_id);
    *lease->mutable_episode() = std::move(row.episode);
    lease->set_ttl_s(absl::ToDoubleSeconds(options_.lease_ttl));
  }
  return grpc::Status::OK;
}

grpc::Status CoordinatorService::Heartbeat(grpc::ServerContext*,
                                           const v1::HeartbeatRequest* request,
                                           v1::HeartbeatResponse* response) {
  std::vector<std::string> ids(request->lease_ids().begin(), request->lease_ids().end());
  absl::StatusOr<std::vector<std::string>> lost =
      journal_->Heartbeat(request->worker_id(), ids, options_.now(), options_.lease_ttl);
  if (!lost.ok()) return rpc::ToGrpcStatus(lost.status());
  for (std::string& id : *lost) response->add_expired_lease_ids(std::move(id));
  return grpc::Status::OK;
}

grpc::Status CoordinatorService::ReportEpisode(grpc::ServerContext*,
                                               const v1::ReportEpisodeRequest* request,
                                               v1::ReportEpisodeResponse* response) {
  const v1::EpisodeResult& result = request->result();
  if (result.episode_id().empty()) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "result has no episode_id");
  }
  if (result.status() != v1::EPISODE_DONE && result.status() != v1::EPISODE_FAILED) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "result status must be EPISODE_DONE or EPISODE_FAILED");
  }
  const absl::Time now = options_.now();
  absl::StatusOr<CommitOutcome> outcome =
      journal_->Commit(request->lease_id(), result, now);
  if (!outcome.ok()) return rpc::ToGrpcStatus(outcome.status());
  if (*outcome == CommitOutcome::kUnknownLease) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        absl::StrCat("unknown episode '", result.episode_id(), "'"));
  }
  response->set_accepted(*outcome == CommitOutcome::kAccepted ||
                         *outcome == CommitOutcome::kFailed);
  if (base::LogEnabled(base::LogLevel::kVerbose)) {
    const char* outcome_name = *outcome == CommitOutcome::kAccepted    ? "accepted"
                               : *outcome == CommitOutcome::kDuplicate ? "duplicate"
                               : *outcome == CommitOutcome::kRetry     ? "retry"
                                                                       : "failed";
    base::LogVerbose(
        "coordinator",
        result.status() == v1::EPISODE_DONE ? "episode reported" : "episode failed",
        {{"sweep", result.sweep_id()},
         {"episode", result.episode_id()},
         {"worker", result.worker_id()},
         {"outcome", outcome_name},
         {"reason", result.failure_reason()}});
  }
  if (*outcome == CommitOutcome::kAccepted) {
    absl::MutexLock lock(&mu_);
    AddToTally(TallyFor(result.sweep_id()), result, now);
  }
  if (*outcome == CommitOutcome::kAccepted || *outcome == CommitOutcome::kFailed) {
    if (absl::Status s = MaybeFinish(result.sweep_id()); !s.ok()) {
      base::LogError("coordinator", "report failed",
                     {{"sweep", result.sweep_id()}, {"error", s.message()}});
    }
  }
  return grpc::Status::OK;
}

absl::Status CoordinatorService::MaybeFinish(const std::string& sweep_id) {
  absl::MutexLock lock(&finish_mu_);
  absl::StatusOr<SweepCounts> counts = journal_->Counts(sweep_id);
  if (!counts.ok()) return counts.status();
  if (counts->pending > 0 || counts->running > 0) return absl::OkStatus();
  // The report is written before the sweep is marked done, so whoever sees DONE can fetch it;
  // a crash in between leaves the sweep running-but-complete, and FinishPending redoes it.
  if (options_.finisher && !journal_->GetReport(sweep_id, "md").ok()) {
    absl::StatusOr<SweepRow> row = journal_->GetSweep(sweep_id);
    if (!row.ok()) return row.status();
    if (row->state == v1::SWEEP_CANCELLED) return absl::OkStatus();
    absl::StatusOr<std::vector<v1::EpisodeResult>> results = journal_->Results(sweep_id);
    if (!results.ok()) return results.status();
    if (absl::Status s = options_.finisher(journal_, *row, *results); !s.ok()) return s;
  }
  absl::StatusOr<bool> finished = journal_->FinishIfComplete(sweep_id, options_.now());
  if (finished.ok() && *finished) NoteSweepStateChanged();
  return finished.status();
}

void CoordinatorService::NoteSweepStateChanged() {
  absl::MutexLock lock(&state_mu_);
  ++state_changes_;
  state_changed_.SignalAll();
}

void CoordinatorService::FinishIdleSweeps() {
  // A lease can end a sweep's last episodes without a report (an unreadable spec, the last
  // attempt's lease expired); nothing else would then finish the sweep.
  absl::StatusOr<std::vector<SweepRow>> sweeps = journal_->ListSweeps();
  if (!sweeps.ok()) return;
  for (const SweepRow& row : *sweeps) {
    if (row.state != v1::SWEEP_RUNNING) continue;
    if (absl::Status s = MaybeFinish(row.sweep_id); !s.ok()) {
      base::LogError("coordinator", "report failed",
                     {{"sweep", row.sweep_id}, {"error", s.message()}});
    }
  }
}

absl::Status CoordinatorService::FinishPending() {
  absl::StatusOr<std::vector<SweepRow>> sweeps = journal_->ListSweeps();
  if (!sweeps.ok()) return sweeps.status();
  for (const SweepRow& row : *sweeps) {
    if (row.state == v1::SWEEP_CANCELLED) continue;
    if (absl::Status s = MaybeFinish(row.sweep_id); !s.ok()) return s;
  }
  return absl::OkStatus();
}

grpc::Status CoordinatorService::GetReport(grpc::ServerContext*,
                                           const v1::GetReportRequest* request,
                                           v1::GetReportResponse* response) {
  const std::string format = request->format().empty() ? "md" : request->format();
  if (format != "md" && format != "csv" && format != "json" && format != "latex") {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        absl::StrCat("unknown report format '", format,
                                     "' (md, csv, json, latex)"));
  }
  if (!journal_->GetSweep(request->sweep_id()).ok()) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        absl::StrCat("unknown sweep id '", request->sweep_id(), "'"));
  }
  absl::StatusOr<std::string> content = journal_->GetReport(request->sweep_id(), format);
  if (!content.ok()) return rpc::ToGrpcStatus(content.status());
  response->set_content(*content);
  absl::StatusOr<std::string> marker = journal_->GetReport(request->sweep_id(), "synthetic");
  response->set_synthetic(marker.ok() && *marker == "1");
  return grpc::Status::OK;
}

}  // namespace uavfarm::coordinator
