// The coordinator service with real gRPC on loopback and real pull loops, driven by a runner
// that derives its result from the episode seed (the closed loop itself is tested elsewhere).
#include <atomic>
#include <filesystem>
#include <map>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "coordinator/server.h"
#include "gmock/gmock.h"
#include "grpcpp/create_channel.h"
#include "gtest/gtest.h"
#include "sim_worker/episode/llm_client.h"
#include "sim_worker/worker/pull_loop.h"
#include "tests/common/unix_time.h"
#include "tests/common/wait.h"

namespace uavfarm::coordinator {
namespace {

using ::testing::HasSubstr;

class SeedRunner : public episode::EpisodeRunner {
 public:
  explicit SeedRunner(absl::Duration per_episode = absl::ZeroDuration())
      : per_episode_(per_episode) {}
  absl::StatusOr<v1::EpisodeResult> Run(const v1::EpisodeSpec& e,
                                        const std::atomic<bool>& cancelled) override {
    absl::Time until = absl::Now() + per_episode_;
    while (absl::Now() < until) {
      if (cancelled) return absl::CancelledError("lease lost");
      absl::SleepFor(absl::Milliseconds(5));
    }
    ++runs;
    v1::EpisodeResult r;
    v1::CapResult* cap = r.add_caps();
    cap->set_cap(e.iteration_cap());
    cap->set_completeness((e.seed() % 5) / 4.0);
    cap->set_success(e.seed() % 5 == 4);
    v1::IterationRecord* it = r.add_iterations();
    it->mutable_generator_usage()->set_prompt_tokens(100);
    it->set_cost_usd(0.01);
    return r;
  }
  std::atomic<int> runs{0};

 private:
  absl::Duration per_episode_;
};

std::string FreshJournal() {
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) /
       absl::StrCat(::testing::UnitTest::GetInstance()->current_test_info()->name(), ".db"))
          .string();
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  return path;
}

v1::SweepSpec SmallSpec(int reps) {
  v1::SweepSpec spec;
  spec.set_name("farm");
  v1::SuiteRef* suite = spec.add_suites();
  suite->mutable_clgsce()->set_directory(UAVFARM_CLGSCE_DIR);
  suite->mutable_clgsce()->set_set("advanced");
  spec.add_methods()->set_name("gsce");
  spec.add_methods()->set_name("clgsce");
  spec.set_repetitions(reps);
  spec.add_iteration_caps(2);
  spec.set_task_filter("1-5");
  spec.set_seed(11);
  spec.set_generator_profile("p");
  spec.set_evaluator_profile("p");
  return spec;
}

struct Farm {
  explicit Farm(CoordinatorOptions options, const std::string& journal = "") {
    options.finisher = [this](Journal*, const SweepRow& row,
                              const std::vector<v1::EpisodeResult>& rs) {
      absl::MutexLock lock(&mu);
      ++finished[row.sweep_id];
      finished_results = rs.size();
      return server->journal()->PutReport(row.sweep_id, "md", absl::StrCat("# ", rs.size()));
    };
    auto s = CoordinatorServer::Start(journal.empty() ? FreshJournal() : journal,
                                      "127.0.0.1:0", options);
    EXPECT_TRUE(s.ok()) << s.status();
    server = *std::move(s);
    channel = grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials());
    stub = v1::Coordinator::NewStub(channel);
  }
  // Submits `spec`; the test fails if the coordinator refuses it.
  v1::SubmitSweepResponse Submit(const v1::SweepSpec& spec) {
    v1::SubmitSweepRequest req;
    *req.mutable_spec() = spec;
    v1::SubmitSweepResponse resp;
    grpc::ClientContext ctx;
    grpc::Status s = stub->SubmitSweep(&ctx, req, &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return resp;
  }

  // Leases one episode for `worker_id`, as a worker's pull loop would; the test fails if the
  // call does.
  v1::LeaseEpisodesResponse Lease(const std::string& worker_id) {
    v1::LeaseEpisodesRequest req;
    req.set_worker_id(worker_id);
    v1::LeaseEpisodesResponse resp;
    grpc::ClientContext ctx;
    grpc::Status s = stub->LeaseEpisodes(&ctx, req, &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return resp;
  }

  std::unique_ptr<CoordinatorServer> server;
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::Coordinator::Stub> stub;
  absl::Mutex mu;
  std::map<std::string, int> finished;
  size_t finished_results = 0;
};

// Bounds on what a submitter may ask for: refused with the bound and the count, nothing
// journalled; a re-submitted sweep resumes whatever the open-sweep count.
TEST(FarmBoundsTest, SweepsPastTheBoundsAreRefusedNamingBoundAndCount) {
  CoordinatorOptions options;
  options.max_open_sweeps = 1;
  options.max_episodes_per_sweep = 1000;
  options.max_spec_bytes = 4096;
  Farm farm(options);
  auto submit = [&](const v1::SweepSpec& spec) {
    v1::SubmitSweepRequest req;
    *req.mutable_spec() = spec;
    v1::SubmitSweepResponse resp;
    grpc::ClientContext ctx;
    return farm.stub->SubmitSweep(&ctx, req, &resp);
  };
  grpc::Status huge = submit(SmallSpec(1000000000));
  EXPECT_EQ(huge.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(huge.error_message(),
              HasSubstr("expands to 10000000000 episodes (tasks x methods x evaluator "
                        "configurations x repetitions), above the bound of 1000 episodes"));
  v1::SweepSpec big = SmallSpec(1);
  big.set_task_filter(std::string(5000, ' ') + "1");
  grpc::Status large = submit(big);
  EXPECT_EQ(large.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(large.error_message(), HasSubstr("above the bound of 4096 bytes per spec"));
  EXPECT_TRUE(farm.server->journal()->ListSweeps()->empty());

  EXPECT_TRUE(submit(SmallSpec(1)).ok());
  EXPECT_TRUE(submit(SmallSpec(1)).ok());  // The same sweep again: it resumes.
  grpc::Status second = submit(SmallSpec(2));
  EXPECT_EQ(second.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(second.error_message(),
              HasSubstr("1 sweeps are running, the bound of open sweeps is 1"));
}

// A cancelled sweep resumes explicitly: its cancelled episodes are handed out again.
TEST(FarmResumeTest, ACancelledSweepResumesAndOnlyACancelledOne) {
  Farm farm(CoordinatorOptions{});
  const std::string id = farm.Submit(SmallSpec(1)).sweep_id();
  auto resume = [&](const std::string& sweep_id, v1::ResumeSweepResponse* resp) {
    v1::ResumeSweepRequest req;
    req.set_sweep_id(sweep_id);
    grpc::ClientContext ctx;
    return farm.stub->ResumeSweep(&ctx, req, resp);
  };
  v1::ResumeSweepResponse running;
  ASSERT_TRUE(resume(id, &running).ok());
  EXPECT_EQ(running.resumed(), 0);  // Running: nothing to do.

  EXPECT_EQ(farm.Lease("w").leases_size(), 1);
  ASSERT_TRUE(farm.server->journal()->Cancel(id, At(0)).ok());
  EXPECT_EQ(farm.Lease("w").leases_size(), 0);
  v1::ResumeSweepResponse resumed;
  ASSERT_TRUE(resume(id, &resumed).ok());
  EXPECT_EQ(resumed.resumed(), 9);  // 10 episodes, one of them still leased.
  EXPECT_EQ(farm.server->journal()->GetSweep(id)->state, v1::SWEEP_RUNNING);
  EXPECT_EQ(farm.Lease("w").leases_size(), 1);

  v1::ResumeSweepResponse unknown;
  EXPECT_EQ(resume("nope", &unknown).error_code(), grpc::StatusCode::NOT_FOUND);
}

worker::PullLoopOptions WorkerOptions(const std::string& id) {
  worker::PullLoopOptions o;
  o.worker_id = id;
  o.heartbeat = absl::Milliseconds(200);
  o.idle_poll = absl::Milliseconds(50);
  return o;
}

TEST(FarmTest, TwoWorkersCompleteASweepExactlyOnce) {
  Farm farm(CoordinatorOptions{});
  const v1::SubmitSweepResponse resp = farm.Submit(SmallSpec(2));
  EXPECT_EQ(resp.episodes(), 5 * 2 * 2);

  SeedRunner runner;
  worker::PullLoopOptions a = WorkerOptions("w1"), b = WorkerOptions("w2");
  a.exit_when_idle = b.exit_when_idle = true;
  worker::PullLoop w1(farm.channel, &runner, a), w2(farm.channel, &runner, b);
  std::thread t1([&] { w1.Run(); }), t2([&] { w2.Run(); });

  // Watch until done; the last status says DONE with every episode.
  grpc::ClientContext wctx;
  v1::WatchSweepRequest wreq;
  wreq.set_sweep_id(resp.sweep_id());
  auto stream = farm.stub->WatchSweep(&wctx, wreq);
  v1::SweepStatus status, last;
  int updates = 0;
  while (stream->Read(&status)) {
    last = status;
    ++updates;
  }
  EXPECT_TRUE(stream->Finish().ok());
  t1.join();
  t2.join();
  EXPECT_GE(updates, 1);
  EXPECT_EQ(last.state(), v1::SWEEP_DONE);
  EXPECT_EQ(last.done(), 20);
  EXPECT_EQ(last.llm_calls(), 20);
  EXPECT_EQ(last.tokens(), 2000);
  EXPECT_EQ(runner.runs, 20);
  EXPECT_EQ(w1.episodes_reported() + w2.episodes_reported(), 20);
  {
    absl::MutexLock lock(&farm.mu);
    EXPECT_EQ(farm.finished[resp.sweep_id()], 1);
    EXPECT_EQ(farm.finished_results, 20u);
  }
  auto results = farm.server->journal()->Results(resp.sweep_id());
  ASSERT_EQ(results->size(), 20u);
  std::set<std::string> ids;
  for (const auto& r : *results) ids.insert(r.episode_id());
  EXPECT_EQ(ids.size(), 20u);

  grpc::ClientContext rctx;
  v1::GetReportRequest rreq;
  rreq.set_sweep_id(resp.sweep_id());
  v1::GetReportResponse report;
  ASSERT_TRUE(farm.stub->GetReport(&rctx, rreq, &report).ok());
  EXPECT_EQ(report.content(), "# 20");

  // Submitting the same spec again names the same sweep and does no new work.
  EXPECT_EQ(farm.Submit(SmallSpec(2)).sweep_id(), resp.sweep_id());
  EXPECT_EQ(farm.server->journal()->Counts(resp.sweep_id())->done, 20);
}

// The progress tally of a sweep is built from the journal the first time it is needed; when
// that first need is a report, the report was already in the journal and must not count twice.
// (A sweep reported before anyone watched it showed 21 LLM calls for 20.)
TEST(FarmTest, ProgressCountsAReportMadeBeforeAnyStatusOnce) {
  Farm farm(CoordinatorOptions{});
  const v1::SubmitSweepResponse resp = farm.Submit(SmallSpec(1));
  SeedRunner runner;
  std::atomic<bool> cancelled{false};
  for (int i = 0; i < 2; ++i) {
    const v1::LeaseEpisodesResponse lease = farm.Lease("w1");
    ASSERT_EQ(lease.leases_size(), 1);
    v1::ReportEpisodeRequest rreq;
    rreq.set_lease_id(lease.leases(0).lease_id());
    *rreq.mutable_result() = *runner.Run(lease.leases(0).episode(), cancelled);
    rreq.mutable_result()->set_episode_id(lease.leases(0).episode().episode_id());
    rreq.mutable_result()->set_sweep_id(resp.sweep_id());
    rreq.mutable_result()->set_worker_id("w1");
    rreq.mutable_result()->set_status(v1::EPISODE_DONE);
    v1::ReportEpisodeResponse rresp;
    grpc::ClientContext rctx;
    ASSERT_TRUE(farm.stub->ReportEpisode(&rctx, rreq, &rresp).ok());
    ASSERT_TRUE(rresp.accepted());
  }
  v1::GetSweepRequest greq;
  greq.set_sweep_id(resp.sweep_id());
  v1::SweepStatus status;
  grpc::ClientContext gctx;
  ASSERT_TRUE(farm.stub->GetSweep(&gctx, greq, &status).ok());
  EXPECT_EQ(status.done(), 2);
  EXPECT_EQ(status.llm_calls(), 2);
  EXPECT_EQ(status.tokens(), 200);
  EXPECT_NEAR(status.cost_usd(), 0.02, 1e-12);
}

TEST(FarmTest, AWatcherSeesTheEndOfASweepAtOnceNotAtItsNextTick) {
  CoordinatorOptions options;
  // Progress ticks far apart; the end must not wait for one.
  options.watch_interval = absl::Seconds(60);
  Farm farm(options);
  const v1::SubmitSweepResponse resp = farm.Submit(SmallSpec(1));

  grpc::ClientContext wctx;
  v1::WatchSweepRequest wreq;
  wreq.set_sweep_id(resp.sweep_id());
  auto stream = farm.stub->WatchSweep(&wctx, wreq);
  v1::SweepStatus first;
  ASSERT_TRUE(stream->Read(&first));
  EXPECT_EQ(first.state(), v1::SWEEP_RUNNING);

  SeedRunner runner;
  worker::PullLoopOptions o = WorkerOptions("w1");
  o.exit_when_idle = true;
  worker::PullLoop loop(farm.channel, &runner, o);
  const absl::Time start = absl::Now();
  std::thread t([&] { loop.Run(); });
  v1::SweepStatus status, last;
  while (stream->Read(&status)) last = status;
  EXPECT_TRUE(stream->Finish().ok());
  t.join();
  EXPECT_EQ(last.state(), v1::SWEEP_DONE);
  EXPECT_EQ(last.done(), 10);
  EXPECT_LT(absl::Now() - start, absl::Seconds(30)) << "the watcher waited for its next tick";
}

TEST(FarmTest, ALostWorkersLeaseExpiresAndAnotherWorkerRedoesIt) {
  CoordinatorOptions options;
  options.lease_ttl = absl::Milliseconds(600);
  Farm farm(options);
  v1::SweepSpec spec = SmallSpec(1);
  spec.set_task_filter("1");
  spec.mutable_methods()->DeleteSubrange(1, 1);
  const v1::SubmitSweepResponse resp = farm.Submit(spec);
  ASSERT_EQ(resp.episodes(), 1);

  // A worker that takes the lease and then stops heartbeating (as if killed).
  ASSERT_EQ(farm.Lease("doomed").leases_size(), 1);
  SeedRunner runner;
  worker::PullLoop survivor(farm.channel, &runner, WorkerOptions("survivor"));
  std::thread t([&] { survivor.Run(); });
  for (int i = 0; i < 100 && farm.server->journal()->Counts(resp.sweep_id())->done < 1; ++i) {
    absl::SleepFor(absl::Milliseconds(50));
  }
  survivor.Stop();
  t.join();
  auto results = farm.server->journal()->Results(resp.sweep_id());
  ASSERT_EQ(results->size(), 1u);
  EXPECT_EQ((*results)[0].worker_id(), "survivor");
  EXPECT_EQ((*results)[0].attempts(), 2);
}

TEST(FarmTest, BadRequestsGetClearErrorsAndWriteNothing) {
  Farm farm(CoordinatorOptions{});
  v1::SubmitSweepRequest req;
  *req.mutable_spec() = SmallSpec(1);
  req.mutable_spec()->mutable_methods(0)->set_name("mystery");
  v1::SubmitSweepResponse resp;
  grpc::ClientContext ctx;
  grpc::Status s = farm.stub->SubmitSweep(&ctx, req, &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("methods[0].name: unknown method 'mystery'"));
  EXPECT_TRUE(farm.server->journal()->ListSweeps()->empty());

  for (int which = 0; which < 3; ++which) {
    grpc::ClientContext c;
    grpc::Status st;
    if (which == 0) {
      v1::GetSweepRequest r;
      r.set_sweep_id("nope");
      v1::SweepStatus out;
      st = farm.stub->GetSweep(&c, r, &out);
    } else if (which == 1) {
      v1::CancelSweepRequest r;
      r.set_sweep_id("nope");
      v1::CancelSweepResponse out;
      st = farm.stub->CancelSweep(&c, r, &out);
    } else {
      v1::GetReportRequest r;
      r.set_sweep_id("nope");
      v1::GetReportResponse out;
      st = farm.stub->GetReport(&c, r, &out);
    }
    EXPECT_EQ(st.error_code(), grpc::StatusCode::NOT_FOUND) << which;
    EXPECT_THAT(st.error_message(), HasSubstr("unknown sweep id 'nope'"));
  }
}

TEST(FarmTest, RestartedCoordinatorResumesFromItsJournal) {
  const std::string journal = FreshJournal();
  std::string sweep_id;
  CoordinatorOptions options;
  options.lease_ttl = absl::Seconds(1);  // The stopped worker's lease expires quickly.
  {
    Farm farm(options, journal);
    sweep_id = farm.Submit(SmallSpec(1)).sweep_id();
    // Run a few episodes, then stop the coordinator mid-sweep.
    SeedRunner runner(absl::Milliseconds(20));
    worker::PullLoop w(farm.channel, &runner, WorkerOptions("w"));
    std::thread t([&] { w.Run(); });
    EXPECT_TRUE(WaitFor([&] { return farm.server->journal()->Counts(sweep_id)->done >= 3; },
                        "three episodes done"));
    w.Stop();
    t.join();
  }
  Farm farm(options, journal);
  EXPECT_GE(farm.server->journal()->Counts(sweep_id)->done, 3);
  SeedRunner runner;
  worker::PullLoopOptions o = WorkerOptions("w");
  o.exit_when_idle = true;
  worker::PullLoop w(farm.channel, &runner, o);
  // The stopped worker's lease (if any) is still live; wait for the sweep rather than idle.
  std::thread t([&] {
    while (farm.server->journal()->Counts(sweep_id)->done +
               farm.server->journal()->Counts(sweep_id)->failed < 10) {
      w.Run();
      absl::SleepFor(absl::Milliseconds(50));
    }
  });
  t.join();
  EXPECT_EQ(farm.server->journal()->Counts(sweep_id)->done, 10);
  EXPECT_EQ(farm.server->journal()->GetSweep(sweep_id)->state, v1::SWEEP_DONE);
}

// An episode as a real model makes it: a little computing, then a wait on the LLM, three
// times. The "gateway" answers after 100 ms and reports `queued_s` of limiter wait.
class LlmWaitingRunner : public episode::EpisodeRunner {
 public:
  LlmWaitingRunner(double queued_s, std::shared_ptr<episode::CpuSlots> cpu,
                   std::shared_ptr<worker::InFlightWindow> window)
      : llm_(
            [queued_s](const v1::CompleteRequest&, absl::Time) {
              absl::SleepFor(absl::Milliseconds(100));
              v1::CompleteResponse response;
              response.set_queued_s(queued_s);
              return absl::StatusOr<v1::CompleteResponse>(response);
            },
            Observed(std::move(cpu), std::move(window))) {}

  absl::StatusOr<v1::EpisodeResult> Run(const v1::EpisodeSpec& e,
                                        const std::atomic<bool>& cancelled) override {
    v1::CompleteRequest request;
    request.set_profile("p");
    for (int call = 0; call < 3; ++call) {
      Compute();
      absl::StatusOr<v1::CompleteResponse> r = llm_.Complete(request, cancelled);
      if (!r.ok()) return r.status();
    }
    Compute();
    v1::EpisodeResult result;
    result.add_caps()->set_cap(e.iteration_cap());
    return result;
  }
  std::atomic<int> peak_computing{0};

 private:
  static episode::LlmClientOptions Observed(std::shared_ptr<episode::CpuSlots> cpu,
                                            std::shared_ptr<worker::InFlightWindow> window) {
    episode::LlmClientOptions o;
    o.on_response = worker::WindowObserver(std::move(window), std::move(cpu));
    return o;
  }
  void Compute() {
    const int now = ++computing_;
    int seen = peak_computing.load();
    while (now > seen && !peak_computing.compare_exchange_weak(seen, now)) {
    }
    absl::SleepFor(absl::Milliseconds(2));
    --computing_;
  }
  episode::LlmClient llm_;
  std::atomic<int> computing_{0};
};

// Runs SmallSpec(6) (60 episodes) on one pull loop with two CPU slots; returns its peak of
// episodes in flight and, through `runner`, the peak computing at once.
int PeakInFlight(double queued_s, int* peak_computing) {
  Farm farm(CoordinatorOptions{});
  const std::string sweep = farm.Submit(SmallSpec(6)).sweep_id();
  auto cpu = std::make_shared<episode::CpuSlots>(2);
  auto window = std::make_shared<worker::InFlightWindow>(2, 64);
  LlmWaitingRunner runner(queued_s, cpu, window);
  worker::PullLoopOptions o = WorkerOptions("w");
  o.exit_when_idle = true;
  o.cpu = cpu;
  o.window = window;
  worker::PullLoop loop(farm.channel, &runner, o);
  loop.Run();
  EXPECT_EQ(farm.server->journal()->Counts(sweep)->done, 60);
  EXPECT_EQ(loop.episodes_reported(), 60);
  *peak_computing = runner.peak_computing;
  return loop.peak_in_flight();
}

TEST(FarmTest, EpisodesWaitingOnTheLlmDoNotHoldTheCpuAndMoreAreLeased) {
  int peak_computing = 0;
  const int peak = PeakInFlight(/*queued_s=*/0, &peak_computing);
  // Every call is admitted at once and the cores idle while episodes wait: the window grows
  // well past the two CPU slots, while never more than two episodes compute at a time.
  EXPECT_GE(peak, 10);
  EXPECT_LE(peak_computing, 2);
}

TEST(FarmTest, EpisodesInFlightStayAtTheCpuSlotsWhileTheGatewayQueuesCalls) {
  int peak_computing = 0;
  EXPECT_EQ(PeakInFlight(/*queued_s=*/0.5, &peak_computing), 2);
  EXPECT_LE(peak_computing, 2);
}

TEST(FarmTest, StoppingALoopCancelsEveryEpisodeInFlight) {
  Farm farm(CoordinatorOptions{});
  farm.Submit(SmallSpec(6));
  SeedRunner runner(absl::Seconds(60));
  worker::PullLoopOptions o = WorkerOptions("w");
  o.window = std::make_shared<worker::InFlightWindow>(8, 8);
  worker::PullLoop loop(farm.channel, &runner, o);
  std::thread t([&] { loop.Run(); });
  EXPECT_TRUE(WaitFor([&] { return loop.peak_in_flight() >= 8; }, "eight episodes in flight"));
  loop.Stop();
  t.join();  // Returns although each episode would take a minute.
  EXPECT_EQ(runner.runs, 0);
  EXPECT_EQ(loop.episodes_reported(), 0);
}

}  // namespace
}  // namespace uavfarm::coordinator
