// Fault tests of the farm as separate processes on loopback: workers and the coordinator are
// killed with SIGKILL, the gateway is taken down for 20 s, and the sweep must still complete
// with every episode recorded exactly once and the same report as an undisturbed run.
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "coordinator/embedded.h"
#include "coordinator/journal.h"
#include "gmock/gmock.h"
#include "grpcpp/create_channel.h"
#include "gtest/gtest.h"
#include "tests/integration/farm/process.h"
#include "uavfarm/v1/farm.grpc.pb.h"

namespace uavfarm {
namespace {

using ::testing::HasSubstr;
using testing::Process;
using testing::WaitForPort;

const std::string kBin = UAVFARM_BIN_DIR;

v1::SweepSpec FaultSpec() {
  v1::SweepSpec spec;
  spec.set_name("fault");
  spec.set_seed(99);
  v1::SuiteRef* suite = spec.add_suites();
  suite->mutable_clgsce()->set_directory(UAVFARM_CLGSCE_DIR);
  suite->mutable_clgsce()->set_set("advanced");
  spec.set_task_filter("1-5");
  spec.add_methods()->set_name("gsce");
  spec.add_methods()->set_name("clgsce");
  spec.set_repetitions(2);
  spec.add_iteration_caps(0);
  spec.add_iteration_caps(3);
  spec.set_generator_profile("synthetic");
  spec.set_evaluator_profile("synthetic");
  return spec;
}
constexpr int kEpisodes = 5 * 2 * 2;

class Farm {
 public:
  explicit Farm(const std::string& name)
      // The pid keeps the directories of tests that ctest runs in parallel apart.
      : dir_((std::filesystem::path(::testing::TempDir()) /
              absl::StrCat("farm-", name, "-", getpid()))
                 .string()),
        // Reserved, not bound to 0 and read back: the workers are given both addresses before
        // the services start, and the coordinator restarts on its address.
        cport_(ReservePort()), gport_(ReservePort()) {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ + "/gateway.textproto")
        << "cache_path: \"" << dir_ << "/cache.sqlite\"\n"
        << "profiles { name: \"synthetic\" provider: \"synthetic\" model: \"synthetic-error-model\""
           " rpm: 1000000 tpm: 1000000000 max_concurrency: 64 }\n";
    channel_ = grpc::CreateChannel(absl::StrCat("127.0.0.1:", cport_),
                                   grpc::InsecureChannelCredentials());
    stub_ = v1::Coordinator::NewStub(channel_);
  }

  void StartGateway() {
    gateway_ = std::make_unique<Process>(
        std::vector<std::string>{kBin + "/uavfarm-gateway", "--config=" + dir_ + "/gateway.textproto",
                                 absl::StrCat("--grpc_address=127.0.0.1:", gport_),
                                 "--http_address=127.0.0.1:0"},  // Unused here: any port.
        dir_ + "/gateway.log");
    ASSERT_TRUE(WaitForPort(gport_, 30)) << "gateway did not start";
  }
  void StartCoordinator() {
    coordinator_ = std::make_unique<Process>(
        std::vector<std::string>{kBin + "/uavfarm-coordinator",
                                 absl::StrCat("--listen=127.0.0.1:", cport_),
                                 "--journal=" + dir_ + "/journal.db", "--run_root=" + dir_ + "/runs",
                                 "--lease_ttl=2"},
        dir_ + "/coordinator.log");
    ASSERT_TRUE(WaitForPort(cport_, 30)) << "coordinator did not start";
  }
  void StartWorker(int i) {
    workers_.push_back(std::make_unique<Process>(
        std::vector<std::string>{kBin + "/uavfarm-worker",
                                 absl::StrCat("--coordinator=127.0.0.1:", cport_),
                                 absl::StrCat("--gateway=127.0.0.1:", gport_),
                                 absl::StrCat("--worker_id=worker-", i), "--heartbeat=0.5"},
        dir_ + absl::StrCat("/worker-", i, ".log")));
  }

  std::string Submit(const v1::SweepSpec& spec) {
    v1::SubmitSweepRequest req;
    *req.mutable_spec() = spec;
    v1::SubmitSweepResponse resp;
    grpc::ClientContext ctx;
    grpc::Status s = stub_->SubmitSweep(&ctx, req, &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(resp.episodes(), kEpisodes);
    return resp.sweep_id();
  }

  // The sweep's status, or a default one while the coordinator is unreachable.
  v1::SweepStatus Status(const std::string& sweep_id) {
    v1::GetSweepRequest req;
    req.set_sweep_id(sweep_id);
    v1::SweepStatus status;
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(2));
    if (!stub_->GetSweep(&ctx, req, &status).ok()) return v1::SweepStatus();
    return status;
  }

  bool WaitUntil(const std::string& sweep_id, int done_at_least, double seconds) {
    const absl::Time deadline = absl::Now() + absl::Seconds(seconds);
    while (absl::Now() < deadline) {
      v1::SweepStatus s = Status(sweep_id);
      // All episodes in: wait for DONE too, which the coordinator sets once the report is stored.
      if (s.done() + s.failed() >= done_at_least &&
          (done_at_least < kEpisodes || s.state() == v1::SWEEP_DONE)) {
        return true;
      }
      absl::SleepFor(absl::Milliseconds(100));
    }
    return false;
  }

  std::string Report(const std::string& sweep_id) {
    v1::GetReportRequest req;
    req.set_sweep_id(sweep_id);
    v1::GetReportResponse resp;
    grpc::ClientContext ctx;
    grpc::Status s = stub_->GetReport(&ctx, req, &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return resp.content();
  }

  // Every result in the journal, read directly from the SQLite file.
  std::vector<v1::EpisodeResult> JournalResults(const std::string& sweep_id) {
    auto journal = coordinator::Journal::Open(dir_ + "/journal.db");
    EXPECT_TRUE(journal.ok()) << journal.status();
    return *(*journal)->Results(sweep_id);
  }

  Process* coordinator() { return coordinator_.get(); }
  Process* gateway() { return gateway_.get(); }
  Process* worker(int i) { return workers_[i].get(); }
  const std::string& dir() const { return dir_; }
  int coordinator_port() const { return cport_; }

 private:
  std::string dir_;
  int cport_, gport_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Coordinator::Stub> stub_;
  std::unique_ptr<Process> gateway_, coordinator_;
  std::vector<std::unique_ptr<Process>> workers_;
};

void ExpectExactlyOnce(const std::vector<v1::EpisodeResult>& results) {
  std::set<std::string> ids;
  for (const auto& r : results) {
    EXPECT_EQ(r.status(), v1::EPISODE_DONE) << r.episode_id() << ": " << r.failure_reason();
    ids.insert(r.episode_id());
  }
  EXPECT_EQ(results.size(), static_cast<size_t>(kEpisodes));
  EXPECT_EQ(ids.size(), static_cast<size_t>(kEpisodes));
}

// The report of an undisturbed run, computed once for the comparisons.
const std::string& ReferenceReport() {
  static const std::string* report = [] {
    Farm farm("reference");
    farm.StartGateway();
    farm.StartCoordinator();
    farm.StartWorker(1);
    farm.StartWorker(2);
    const std::string id = farm.Submit(FaultSpec());
    EXPECT_TRUE(farm.WaitUntil(id, kEpisodes, 240));
    return new std::string(farm.Report(id));
  }();
  return *report;
}

TEST(FaultTest, KilledWorkerMidSweepLosesNothing) {
  Farm farm("kill-worker");
  farm.StartGateway();
  farm.StartCoordinator();
  farm.StartWorker(1);
  farm.StartWorker(2);
  const std::string id = farm.Submit(FaultSpec());
  ASSERT_TRUE(farm.WaitUntil(id, 3, 120));
  farm.worker(0)->Kill(SIGKILL);
  farm.worker(0)->Wait();
  ASSERT_TRUE(farm.WaitUntil(id, kEpisodes, 240)) << "sweep did not complete; logs in " << farm.dir();
  EXPECT_EQ(farm.Status(id).state(), v1::SWEEP_DONE);
  farm.coordinator()->Kill(SIGTERM);
  farm.coordinator()->Wait();
  ExpectExactlyOnce(farm.JournalResults(id));
}

TEST(FaultTest, KilledCoordinatorResumesToAByteIdenticalReport) {
  const std::string& reference = ReferenceReport();
  ASSERT_FALSE(reference.empty());
  Farm farm("kill-coordinator");
  farm.StartGateway();
  farm.StartCoordinator();
  farm.StartWorker(1);
  farm.StartWorker(2);
  const std::string id = farm.Submit(FaultSpec());
  ASSERT_TRUE(farm.WaitUntil(id, 4, 120));
  farm.coordinator()->Kill(SIGKILL);
  farm.coordinator()->Wait();
  absl::SleepFor(absl::Seconds(1));
  farm.StartCoordinator();  // Same journal, same port: workers reconnect on their own.
  ASSERT_TRUE(farm.WaitUntil(id, kEpisodes, 240)) << "sweep did not resume; logs in " << farm.dir();
  EXPECT_EQ(farm.Report(id), reference);
  farm.coordinator()->Kill(SIGTERM);
  farm.coordinator()->Wait();
  ExpectExactlyOnce(farm.JournalResults(id));
}

TEST(FaultTest, GatewayDownForTwentySecondsStillCompletes) {
  const std::string& reference = ReferenceReport();
  Farm farm("gateway-down");
  farm.StartGateway();
  farm.StartCoordinator();
  farm.StartWorker(1);
  farm.StartWorker(2);
  const std::string id = farm.Submit(FaultSpec());
  ASSERT_TRUE(farm.WaitUntil(id, 2, 120));
  farm.gateway()->Kill(SIGKILL);
  farm.gateway()->Wait();
  absl::SleepFor(absl::Seconds(20));
  farm.StartGateway();  // Same cache file: what was answered before is served from it.
  ASSERT_TRUE(farm.WaitUntil(id, kEpisodes, 240)) << "logs in " << farm.dir();
  EXPECT_EQ(farm.Status(id).failed(), 0);
  EXPECT_EQ(farm.Report(id), reference);
}

// The embedded farm calls its coordinator and gateway directly instead of over RPC; that must
// change nothing a user sees: same episodes, same report as worker processes over gRPC.
TEST(FaultTest, EmbeddedRunReportsByteForByteWhatTheProcessFarmReports) {
  const std::string& reference = ReferenceReport();
  ASSERT_FALSE(reference.empty());
  coordinator::EmbeddedOptions options;
  options.run_root = (std::filesystem::path(::testing::TempDir()) /
                      absl::StrCat("farm-embedded-", getpid()))
                         .string();
  std::filesystem::remove_all(options.run_root);
  options.workers = 2;
  options.progress = nullptr;
  absl::StatusOr<coordinator::EmbeddedResult> run = coordinator::RunEmbedded(FaultSpec(), options);
  ASSERT_TRUE(run.ok()) << run.status();
  EXPECT_EQ(run->status.done(), kEpisodes);
  EXPECT_EQ(run->report_md, reference);
}

TEST(FaultTest, MalformedSpecsAndUnknownIdsFailClearlyAndWriteNothing) {
  Farm farm("bad-input");
  farm.StartGateway();
  farm.StartCoordinator();
  const std::string bad = farm.dir() + "/bad.textproto";
  std::ofstream(bad) << "name: \"bad\"\nmethods { name: \"no_such_method\" }\nrepetitions: 0\n";
  const std::string cli = absl::StrCat(kBin, "/uavfarm");
  const std::string addr = absl::StrCat(" --coordinator=127.0.0.1:", farm.coordinator_port());
  auto run = [](const std::string& cmd, int* code) {
    std::string out;
    FILE* p = popen((cmd + " 2>&1").c_str(), "r");
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    *code = WEXITSTATUS(pclose(p));
    return out;
  };
  int code = 0;
  std::string out = run(cli + " submit " + bad + addr, &code);
  EXPECT_NE(code, 0);
  EXPECT_THAT(out, HasSubstr("methods[0].name: unknown method 'no_such_method'"));
  EXPECT_THAT(out, HasSubstr("repetitions: 0 is not ≥ 1"));
  EXPECT_THAT(out, HasSubstr("suites: at least one suite is needed"));
  out = run(cli + " submit " + farm.dir() + "/missing.textproto" + addr, &code);
  EXPECT_NE(code, 0);
  EXPECT_THAT(out, HasSubstr("missing.textproto: no such file"));
  out = run(cli + " report no-such-sweep" + addr, &code);
  EXPECT_NE(code, 0);
  EXPECT_THAT(out, HasSubstr("unknown sweep id 'no-such-sweep'"));
  out = run(cli + " watch no-such-sweep" + addr, &code);
  EXPECT_NE(code, 0);
  EXPECT_THAT(out, HasSubstr("unknown sweep id 'no-such-sweep'"));
  farm.coordinator()->Kill(SIGTERM);
  farm.coordinator()->Wait();
  auto journal = coordinator::Journal::Open(farm.dir() + "/journal.db");
  ASSERT_TRUE(journal.ok());
  EXPECT_TRUE((*journal)->ListSweeps()->empty());
}

}  // namespace
}  // namespace uavfarm
