// The log as a user of `uavfarm` sees it on stderr: with --log_format=json every line is a JSON
// object (progress included, stderr being a file here), --log_level=verbose adds the per-episode
// and per-iteration events with sweep and episode ids, and a default eval-accuracy prints its
// result without a line per gateway call.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace uavfarm {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Quote(const std::string& s) { return absl::StrCat("'", s, "'"); }

class LogCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           absl::StrCat("log_cli-", ::testing::UnitTest::GetInstance()->current_test_info()->name(),
                        "-", getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // Runs uavfarm with `args`, stdout and stderr to files of their own (so neither is a TTY).
  Outcome Uavfarm(const std::vector<std::string>& args) {
    std::string command = Quote(std::string(UAVFARM_BIN_DIR) + "/uavfarm");
    for (const std::string& a : args) absl::StrAppend(&command, " ", Quote(a));
    absl::StrAppend(&command, " >", Quote((dir_ / "out").string()), " 2>",
                    Quote((dir_ / "err").string()), " </dev/null");
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ReadAll(dir_ / "out"),
            ReadAll(dir_ / "err")};
  }

  fs::path dir_;
};

TEST_F(LogCliTest, JsonVerboseRunWritesOnlyJsonLinesWithPerEpisodeEvents) {
  const Outcome o = Uavfarm({"run", std::string(UAVFARM_SOURCE_DIR) + "/specs/smoke.textproto",
                             "--clgsce", UAVFARM_CLGSCE_DIR, "--run_root", (dir_ / "runs").string(),
                             "--workers", "2", "--log_format=json", "--log_level=verbose"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  std::set<std::string> messages;
  std::set<std::string> components;
  int lines = 0;
  for (absl::string_view line : absl::StrSplit(o.err, '\n', absl::SkipEmpty())) {
    ++lines;
    nlohmann::json j;
    ASSERT_NO_THROW(j = nlohmann::json::parse(line)) << "not a JSON line: " << line;
    ASSERT_TRUE(j.is_object()) << line;
    for (const char* key : {"ts", "level", "component", "msg"}) {
      ASSERT_TRUE(j.contains(key)) << key << " missing: " << line;
    }
    const std::string msg = j["msg"];
    messages.insert(msg);
    components.insert(j["component"].get<std::string>());
    if (msg == "episode leased" || msg == "episode reported" || msg == "iteration evaluated") {
      EXPECT_FALSE(j.value("sweep", "").empty()) << line;
      EXPECT_FALSE(j.value("episode", "").empty()) << line;
    }
    if (msg == "iteration evaluated") {
      EXPECT_THAT(j.value("verdict", ""), ::testing::AnyOf("YES", "NO")) << line;
    }
  }
  EXPECT_GT(lines, 0);
  for (const char* event : {"episode leased", "episode reported", "iteration generated",
                            "iteration executed", "iteration evaluated"}) {
    EXPECT_TRUE(messages.count(event)) << "no '" << event << "' event in:\n" << o.err;
  }
  EXPECT_TRUE(components.count("coordinator")) << o.err;
  EXPECT_TRUE(components.count("worker")) << o.err;
  EXPECT_TRUE(components.count("progress")) << "the piped progress line is an event too";
  // The result is on stdout as before.
  EXPECT_THAT(o.out, HasSubstr("smoke"));
}

TEST_F(LogCliTest, DefaultRunHasNoPerEpisodeEvents) {
  const Outcome o = Uavfarm({"run", std::string(UAVFARM_SOURCE_DIR) + "/specs/smoke.textproto",
                             "--clgsce", UAVFARM_CLGSCE_DIR, "--run_root", (dir_ / "runs").string(),
                             "--workers", "2"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_THAT(o.err, Not(HasSubstr("episode leased")));
  EXPECT_THAT(o.err, Not(HasSubstr("iteration evaluated")));
}

TEST_F(LogCliTest, EvalAccuracyPrintsNoLinePerCallUnlessVerbose) {
  const Outcome quiet = Uavfarm({"eval-accuracy", "--clgsce", UAVFARM_CLGSCE_DIR});
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_THAT(quiet.out, HasSubstr("SYNTHETIC LLM"));
  EXPECT_THAT(quiet.err, Not(HasSubstr("complete profile=")));
  const std::vector<std::string> quiet_lines =
      absl::StrSplit(quiet.err, '\n', absl::SkipEmpty());
  EXPECT_LE(quiet_lines.size(), 2u) << quiet.err;

  const Outcome verbose =
      Uavfarm({"eval-accuracy", "--clgsce", UAVFARM_CLGSCE_DIR, "--log_level=verbose"});
  ASSERT_EQ(verbose.exit_code, 0) << verbose.err;
  EXPECT_EQ(verbose.out, quiet.out) << "the log level never changes the result";
  int calls = 0;
  for (absl::string_view line : absl::StrSplit(verbose.err, '\n', absl::SkipEmpty())) {
    calls += absl::StrContains(line, "VERBOSE gateway: complete profile=") ? 1 : 0;
  }
  EXPECT_GE(calls, 100) << "the per-call lines are there at the verbose level";
}

TEST_F(LogCliTest, LogFlagsAreCommonToEveryCommandAndCheckedAsUsage) {
  const Outcome help = Uavfarm({"plan", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("\n  --log_format ("));
  EXPECT_THAT(help.out, HasSubstr("\n  --log_level ("));
  const Outcome bad = Uavfarm({"plan", "--sr_a=0.2", "--sr_b=0.9", "--tasks=20",
                               "--log_level=loud"});
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_THAT(bad.err, HasSubstr("--log_level"));
  const Outcome json = Uavfarm({"plan", "--sr_a=0.2", "--sr_b=0.9", "--tasks=20",
                                "--simulations=200", "--log_format=json"});
  EXPECT_EQ(json.exit_code, 0) << json.err;
}

}  // namespace
}  // namespace uavfarm
