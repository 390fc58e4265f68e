// `uavfarm run SPEC` as a real process. On specs it must refuse: a refused spec writes nothing
// (no run directory, journal, reply cache or gateway log), and the message says what is wrong.
// Under real signals: SIGINT hands the leases in flight back and says how to resume; a rerun
// after SIGKILL reclaims the dead run's leases instead of waiting them out. A storage error
// stops the run. `uavfarm submit` follows its sweep across a coordinator restart.
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include <chrono>
#include <memory>
#include <regex>
#include <thread>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/integration/farm/process.h"

namespace uavfarm::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

struct Outcome {
  int exit_code = -1;
  std::string output;
};

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int ExitCode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

// One integer a query of the journal returns (-1 if it cannot be read).
int64_t QueryJournal(const fs::path& journal, const std::string& sql) {
  sqlite3* db = nullptr;
  int64_t value = -1;
  if (sqlite3_open_v2(journal.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(db, 5000);
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK &&
        sqlite3_step(stmt) == SQLITE_ROW) {
      value = sqlite3_column_int64(stmt, 0);
    }
    sqlite3_finalize(stmt);
  }
  sqlite3_close(db);
  return value;
}

// Waits (polling) until `ready` holds, the process has exited or five minutes have passed (a
// bound on a process that hangs, not a timing assertion); returns whether it held.
template <typename Ready>
bool WaitUntil(Process& p, Ready ready) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (p.running()) {
    if (ready()) return true;
    if (std::chrono::steady_clock::now() > give_up) {
      ADD_FAILURE() << "timed out after 5 minutes waiting for the process's progress";
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

class RunCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // Per test and process: ctest may run this binary's tests at once.
    dir_ = fs::path(::testing::TempDir()) /
           absl::StrCat("run_cli-", ::testing::UnitTest::GetInstance()->current_test_info()->name(),
                        "-", getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "runs");
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);  // A failed test's files stay, to look at.
  }

  // A spec of the advanced set with `extra` appended.
  fs::path WriteSpec(const std::string& name, const std::string& extra) {
    const fs::path path = dir_ / (name.empty() ? "unnamed.textproto" : name + ".textproto");
    std::ofstream(path) << "name: \"" << name << "\"\nseed: 3\n"
                        << "suites { clgsce { directory: \"" << UAVFARM_CLGSCE_DIR
                        << "\" set: \"advanced\" } }\n"
                        << "methods { name: \"clgsce\" }\n"
                        << extra;
    return path;
  }

  Outcome Run(std::vector<std::string> args) {
    const fs::path log = dir_ / "run.log";
    fs::remove(log);
    std::vector<std::string> argv = {bin_, "run"};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(), {"--run_root", (dir_ / "runs").string(), "--workers", "2"});
    Process p(argv, log.string());
    EXPECT_TRUE(p.started());
    const int status = p.Wait();
    std::ifstream in(log);
    std::stringstream s;
    s << in.rdbuf();
    return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), s.str()};
  }

  fs::path dir_;
  const std::string bin_ = std::string(UAVFARM_BIN_DIR) + "/uavfarm";
};

TEST_F(RunCliTest, ARefusedSpecWritesNothing) {
  struct Case {
    std::string name, extra, says;
  };
  const std::vector<Case> cases = {
      {"bad-method", "methods { name: \"nope\" } repetitions: 1 iteration_caps: 1\n",
       "unknown method"},
      {"", "repetitions: 1 iteration_caps: 1\n", "name: must not be empty"},
      {"bad-headline", "repetitions: 1 iteration_caps: [1, 3] headline_cap: 2\n",
       "headline_cap: 2 is not one of the sweep's iteration caps (1, 3)"},
      {"bad-filter", "repetitions: 1 iteration_caps: 1 task_filter: \"1-999\"\n",
       "task_filter: '1-999' reaches past the end of suite 'clgsce/advanced', which has 20 tasks"},
  };
  for (const Case& c : cases) {
    const Outcome o = Run({WriteSpec(c.name, c.extra).string()});
    EXPECT_EQ(o.exit_code, 1) << c.name << ": " << o.output;
    EXPECT_THAT(o.output, HasSubstr(c.says)) << c.name;
    EXPECT_TRUE(fs::is_empty(dir_ / "runs")) << c.name << " left files in the run root";
  }
}

TEST_F(RunCliTest, ARegisteredLoopPolicyRunsAndAnUnknownOneIsRefusedNamingTheKnown) {
  const Outcome ok = Run({WriteSpec("best", "methods { name: \"best_of_n\" evaluator: "
                                            "EVALUATOR_NONE policy: \"best_of_n\" }\n"
                                            "repetitions: 1 iteration_caps: 2 task_filter: \"1-2\"\n")
                              .string()});
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_THAT(ReadAll(dir_ / "runs" / "best" / "report" / "methods.csv"), HasSubstr("best_of_n"));
  // Two tasks, both methods: the best_of_n episodes ran to a result, none failed.
  EXPECT_EQ(QueryJournal(dir_ / "runs" / "best" / "journal.db",
                         "SELECT COUNT(*) FROM episodes WHERE status=3"),
            4);

  const Outcome bad = Run({WriteSpec("tree", "methods { name: \"mine\" evaluator: "
                                             "EVALUATOR_NONE policy: \"tree_search\" }\n"
                                             "repetitions: 1 iteration_caps: 1\n")
                               .string()});
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_THAT(bad.output, AllOf(HasSubstr("methods[1].policy: unknown loop policy 'tree_search'"),
                                HasSubstr("best_of_n")));
  EXPECT_FALSE(fs::exists(dir_ / "runs" / "tree"));
}

TEST_F(RunCliTest, ADirectoryAsTheSpecIsAnErrorNamingIt) {
  const Outcome o = Run({dir_.string()});
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_THAT(o.output, HasSubstr(dir_.string() + " is a directory"));
  EXPECT_TRUE(fs::is_empty(dir_ / "runs"));
}

TEST_F(RunCliTest, ASweepPastTheEpisodeBoundIsRefusedBeforeAnythingIsAllocated) {
  const fs::path spec = WriteSpec("huge", "repetitions: 1000000000 iteration_caps: 1\n");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{spec.string()}, {spec.string(), "--dry_run"}}) {
    const Outcome o = Run(args);
    EXPECT_EQ(o.exit_code, 1) << o.output;
    EXPECT_THAT(o.output, AllOf(HasSubstr("expands to 20000000000 episodes"),
                                HasSubstr("bound of 200000 episodes per sweep"),
                                HasSubstr("--max_episodes")));
    EXPECT_TRUE(fs::is_empty(dir_ / "runs"));
  }
  // The bound is the user's to move: 20 tasks x 3 repetitions against a bound of 50.
  const Outcome o = Run({WriteSpec("small", "repetitions: 3 iteration_caps: 1\n").string(),
                         "--dry_run", "--max_episodes", "50"});
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_THAT(o.output, HasSubstr("expands to 60 episodes"));
}

TEST_F(RunCliTest, SigintHandsBackTheLeasesInFlightAndSaysHowToResume) {
  const fs::path spec = WriteSpec("sig", "repetitions: 6 iteration_caps: 3\n");
  const fs::path journal = dir_ / "runs" / "sig" / "journal.db";
  const fs::path log = dir_ / "sig.log";
  const std::vector<std::string> argv = {bin_, "run", spec.string(), "--run_root",
                                         (dir_ / "runs").string(), "--workers", "2"};
  {
    Process p(argv, log.string());
    ASSERT_TRUE(p.started());
    ASSERT_TRUE(WaitUntil(p, [&] {
      return QueryJournal(journal, "SELECT COUNT(*) FROM episodes WHERE status=3") > 0;
    })) << "the run ended before the test saw an episode done: " << ReadAll(log);
    p.Kill(SIGINT);
    const int code = ExitCode(p.Wait());
    const std::string out = ReadAll(log);
    EXPECT_EQ(code, 130) << out;
    EXPECT_THAT(out, AllOf(HasSubstr("interrupted (SIGINT)"), HasSubstr(" of 120 episodes are done"),
                           HasSubstr("To resume, rerun the same command.")));
  }
  // Nothing is left leased, and the handed-back episodes did not spend an attempt.
  EXPECT_EQ(QueryJournal(journal, "SELECT COUNT(*) FROM episodes WHERE status=2"), 0);
  const int64_t done = QueryJournal(journal, "SELECT COUNT(*) FROM episodes WHERE status=3");
  EXPECT_GT(done, 0);
  EXPECT_LT(done, 120);
  EXPECT_EQ(QueryJournal(journal, "SELECT SUM(attempts) FROM episodes"), done);

  // A run killed outright leaves its leases; the rerun reclaims them (its own journal) rather
  // than waiting for them to expire, which would count a lost attempt for each.
  {
    fs::remove(log);
    Process p(argv, log.string());
    ASSERT_TRUE(p.started());
    ASSERT_TRUE(WaitUntil(p, [&] {
      return QueryJournal(journal, "SELECT COUNT(*) FROM episodes WHERE status=2") > 0 &&
             QueryJournal(journal, "SELECT COUNT(*) FROM episodes WHERE status=3") > done;
    })) << ReadAll(log);
    p.Kill(SIGKILL);
    p.Wait();
  }
  ASSERT_GT(QueryJournal(journal, "SELECT COUNT(*) FROM episodes WHERE status=2"), 0);
  {
    fs::remove(log);
    Process p(argv, log.string());
    ASSERT_TRUE(p.started());
    EXPECT_EQ(ExitCode(p.Wait()), 0) << ReadAll(log);
  }
  EXPECT_EQ(QueryJournal(journal, "SELECT COUNT(*) FROM episodes WHERE status=3"), 120);
  EXPECT_EQ(QueryJournal(journal, "SELECT MAX(attempts) FROM episodes"), 1);
  EXPECT_EQ(QueryJournal(journal, "SELECT COUNT(*) FROM episodes WHERE failure LIKE 'lease%'"), 0);
}

// A journal that cannot be written stops the run with a message naming the file; nothing
// committed is lost, and a rerun with room finishes the sweep. The storage limit is the
// process's file-size limit (RLIMIT_FSIZE, with SIGXFSZ ignored so writes fail instead of
// killing the process), which needs no privileges; the failure is a hang if it is not handled,
// which the test's own timeout turns into a failure.
TEST_F(RunCliTest, AStorageErrorStopsTheRunAndARerunWithRoomResumes) {
  const fs::path spec = WriteSpec("full", "repetitions: 20 iteration_caps: 3\n");
  const fs::path journal = dir_ / "runs" / "full" / "journal.db";
  const std::string run = absl::StrCat(bin_, " run ", spec.string(), " --run_root ",
                                       (dir_ / "runs").string(), " --workers 2");
  const fs::path log = dir_ / "full.log";
  {
    Process p({"/bin/sh", "-c", "ulimit -f 3000; trap '' XFSZ; exec " + run}, log.string());
    ASSERT_TRUE(p.started());
    const int code = ExitCode(p.Wait());
    const std::string out = ReadAll(log);
    EXPECT_EQ(code, 1) << out;
    EXPECT_THAT(out, AllOf(HasSubstr(" writing " + fs::absolute(journal).string() + ": "),
                           HasSubstr("every result committed before is kept"),
                           HasSubstr("rerun the same command to resume")));
  }
  const int64_t kept = QueryJournal(journal, "SELECT COUNT(*) FROM episodes WHERE status=3");
  EXPECT_GT(kept, 0);
  EXPECT_LT(kept, 400);
  {
    fs::remove(log);
    Process p({"/bin/sh", "-c", "exec " + run}, log.string());
    ASSERT_TRUE(p.started());
    EXPECT_EQ(ExitCode(p.Wait()), 0) << ReadAll(log);
  }
  EXPECT_EQ(QueryJournal(journal, "SELECT COUNT(*) FROM episodes WHERE status=3"), 400);
  EXPECT_EQ(QueryJournal(journal, "SELECT MAX(attempts) FROM episodes"), 1);
}

// `uavfarm submit` follows its sweep: a coordinator killed and restarted (its journal keeps the
// sweep) is reconnected to, and submit ends only when the sweep does (here: cancelled). A
// cancelled sweep is resumed with `uavfarm resume ID`.
TEST_F(RunCliTest, SubmitFollowsItsSweepAcrossACoordinatorRestart) {
  // Reserved rather than bound to 0 and read from --port_file: the restarted coordinator must
  // come back on the address submit follows, after the first one's port was released.
  const int port = ReservePort();
  const std::string addr = absl::StrCat("127.0.0.1:", port);
  const std::vector<std::string> coordinator = {
      std::string(UAVFARM_BIN_DIR) + "/uavfarm-coordinator", "--listen=" + addr,
      "--journal=" + (dir_ / "journal.db").string(), "--run_root=" + (dir_ / "runs").string()};
  auto first = std::make_unique<Process>(coordinator, (dir_ / "coordinator.log").string());
  ASSERT_TRUE(WaitForPort(port, 60)) << ReadAll(dir_ / "coordinator.log");

  const fs::path spec = WriteSpec("farm", "repetitions: 1 iteration_caps: 1\n"
                                          "generator_profile: \"p\" evaluator_profile: \"p\"\n");
  const fs::path log = dir_ / "submit.log";
  Process submit({bin_, "submit", spec.string(), "--coordinator", addr, "--no_preflight"},
                 log.string());
  ASSERT_TRUE(submit.started());
  const std::regex id_re("farm-[0-9a-f]{10}");
  std::smatch id;
  std::string out;
  ASSERT_TRUE(WaitUntil(submit, [&] {
    out = ReadAll(log);
    return std::regex_search(out, id, id_re);
  })) << ReadAll(log);
  const std::string sweep_id = id.str();

  first->Kill(SIGKILL);
  first.reset();
  Process second(coordinator, (dir_ / "coordinator2.log").string());
  ASSERT_TRUE(WaitForPort(port, 60)) << ReadAll(dir_ / "coordinator2.log");
  EXPECT_TRUE(submit.running()) << "submit gave up on its sweep: " << ReadAll(log);

  Process cancel({bin_, "cancel", sweep_id, "--coordinator", addr},
                 (dir_ / "cancel.log").string());
  EXPECT_EQ(ExitCode(cancel.Wait()), 0) << ReadAll(dir_ / "cancel.log");
  EXPECT_EQ(ExitCode(submit.Wait()), 1);  // A cancelled sweep is not a success.
  EXPECT_THAT(ReadAll(log), HasSubstr("went away; following sweep " + sweep_id + " again"));

  // The cancelled sweep resumes on request: its 20 episodes are handed out again.
  const fs::path resume_log = dir_ / "resume.log";
  Process resume({bin_, "resume", sweep_id, "--coordinator", addr, "--watch=false"},
                 resume_log.string());
  EXPECT_EQ(ExitCode(resume.Wait()), 0) << ReadAll(resume_log);
  EXPECT_THAT(ReadAll(resume_log),
              HasSubstr("resumed 20 cancelled episodes of " + sweep_id));
  EXPECT_EQ(QueryJournal(dir_ / "journal.db", "SELECT COUNT(*) FROM episodes WHERE status=1"), 20);
}

}  // namespace
}  // namespace uavfarm::testing
