// `uavfarm` as a real process: every command answers --help (and `uavfarm help CMD`) on stdout
// with exit 0, refuses a flag it does not read or one that does not exist with exit 2 and a
// message naming the flag, and exits 2 on the usage errors a user makes (missing or extra
// arguments, values a flag cannot take). None of the cases reaches a coordinator or the network.
#include <sys/wait.h>
#include <fcntl.h>
#include <spawn.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

extern char** environ;

namespace uavfarm::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string Read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs build/bin/uavfarm with `args`, stdout and stderr kept apart, in a scratch directory (so
// that the default run root, ./runs, is empty).
Outcome Uavfarm(const std::vector<std::string>& args) {
  static int calls = 0;
  const fs::path dir = fs::path(::testing::TempDir()) /
                       absl::StrCat("cli_usage-", getpid(), "-", ++calls);
  fs::create_directories(dir);
  const std::string out = (dir / "stdout").string(), err = (dir / "stderr").string();
  std::vector<std::string> argv = {std::string(UAVFARM_BIN_DIR) + "/uavfarm"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> c_argv;
  for (std::string& a : argv) c_argv.push_back(a.data());
  c_argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  pid_t pid = -1;
  Outcome o;
  if (posix_spawn(&pid, c_argv[0], &actions, nullptr, c_argv.data(), environ) != 0) {
    ADD_FAILURE() << "cannot start " << argv[0];
    return o;
  }
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  waitpid(pid, &status, 0);
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  o.out = Read(out);
  o.err = Read(err);
  return o;
}

std::string Describe(const std::vector<std::string>& args) {
  std::string s = "uavfarm";
  for (const std::string& a : args) absl::StrAppend(&s, " ", a);
  return s;
}

struct CommandCase {
  std::string name;
  std::string own_flag;        // a flag the command reads
  std::string unrelated_flag;  // a flag of another command, with a valid value
  std::vector<std::vector<std::string>> usage_errors;  // after the command name
};

const std::vector<CommandCase>& Cases() {
  static const auto* cases = new std::vector<CommandCase>{
      {"cancel", "coordinator", "--json", {{}, {"a", "b"}}},
      {"episodes", "failed", "--format=csv", {{}, {"a", "b"}, {"runs/x", "--cap=many"}}},
      {"eval-accuracy", "eval_repetitions", "--workers=2",
       {{},
        {"--clgsce", "/nonexistent", "extra"},
        {"--clgsce=/nonexistent", "--eval_stop_rule=maybe"}}},
      {"export", "format", "--port=1", {{}, {"runs/x", "--format=xml"}}},
      {"fly", "task", "--replace", {{}, {"a.py", "b.py"}}},
      {"help", "", "--json", {{"no-such-command"}, {"run", "show"}}},
      {"plan", "sr_a", "--suite=x.textproto",
       {{"extra"}, {"--sr_a=2", "--sr_b=0.5", "--tasks=10"}, {"--tasks=ten"}}},
      {"plot", "episode", "--coordinator=127.0.0.1:1", {{}, {"a", "b"}}},
      {"report", "format", "--episode=e", {{}, {"a", "b"}, {"runs/x", "--format=xml"}}},
      {"resume", "watch", "--format=md", {{}, {"a", "b"}, {"--nowatch"}}},
      {"run", "workers", "--coordinator=127.0.0.1:1",
       {{}, {"a", "b"}, {"spec.textproto", "--workers=abc"}, {"spec.textproto", "--workers"}}},
      {"show", "full", "--json", {{}, {"a", "b", "c"}, {"run", "ep", "--iteration=last"}}},
      {"submit", "gateway", "--workers=2", {{}, {"a", "b"}, {"spec.textproto", "--nowatch=1"}}},
      {"suites", "clgsce", "--json",
       {{}, {"frob"}, {"show"}, {"show", "--clgsce=/a", "--suite=b"}, {"generate", "--count=x"}}},
      {"validate-suite", "noise", "--json",
       {{}, {"--clgsce=/a", "--suite=b"}, {"--suite=b", "extra"}}},
      {"view", "port", "--format=md", {{}, {"a", "b"}, {"runs/x", "--port=http"}}},
      {"watch", "watch_reconnect_s", "--json", {{}, {"a", "b"}}},
  };
  return *cases;
}

TEST(CliUsageTest, EveryCommandAnswersHelpOnStdout) {
  for (const CommandCase& c : Cases()) {
    SCOPED_TRACE(c.name);
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{c.name, "--help"}, {c.name, "-h"}, {"help", c.name}}) {
      const Outcome o = Uavfarm(args);
      EXPECT_EQ(o.exit_code, 0) << Describe(args) << "\n" << o.err;
      EXPECT_THAT(o.out, StartsWith("usage: uavfarm " + c.name + " ")) << Describe(args);
      EXPECT_THAT(o.out, HasSubstr("\nexample:\n  uavfarm " + c.name)) << Describe(args);
      EXPECT_THAT(o.out, Not(HasSubstr("No flags matched"))) << Describe(args);
      if (!c.own_flag.empty()) {
        // The flag with its type and default, and its help text on the next line.
        EXPECT_THAT(o.out, HasSubstr("\n  --" + c.own_flag + " (")) << Describe(args);
        EXPECT_THAT(o.out, HasSubstr(", default ")) << Describe(args);
      }
      EXPECT_EQ(o.err, "") << Describe(args);
    }
  }
}

TEST(CliUsageTest, HelpCommandEqualsCommandHelp) {
  for (const CommandCase& c : Cases()) {
    EXPECT_EQ(Uavfarm({"help", c.name}).out, Uavfarm({c.name, "--help"}).out) << c.name;
  }
}

TEST(CliUsageTest, HelpListsEveryCommandOnStdout) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"help"}, {"--help"}, {"-h"}}) {
    const Outcome o = Uavfarm(args);
    EXPECT_EQ(o.exit_code, 0) << Describe(args);
    EXPECT_THAT(o.out, StartsWith("usage: uavfarm COMMAND")) << Describe(args);
    for (const CommandCase& c : Cases()) {
      EXPECT_THAT(o.out, HasSubstr("\n  " + c.name + " ")) << Describe(args);
    }
  }
}

TEST(CliUsageTest, FlagOfAnotherCommandIsAUsageErrorNamingItAndTheCommand) {
  for (const CommandCase& c : Cases()) {
    const std::vector<std::string> args = {c.name, c.unrelated_flag};
    const Outcome o = Uavfarm(args);
    const std::string flag = c.unrelated_flag.substr(0, c.unrelated_flag.find('='));
    EXPECT_EQ(o.exit_code, 2) << Describe(args) << "\n" << o.err;
    EXPECT_THAT(o.err, HasSubstr(flag + " is not a flag of '" + c.name + "'")) << Describe(args);
    EXPECT_THAT(o.err, HasSubstr("uavfarm " + c.name + " --help")) << Describe(args);
    if (!c.own_flag.empty()) {
      EXPECT_THAT(o.err, HasSubstr("--" + c.own_flag)) << "lists the command's flags: " << o.err;
    }
    EXPECT_EQ(o.out, "") << Describe(args);
  }
}

TEST(CliUsageTest, TheIssuesExampleSuitesShowJsonIsRefused) {
  const Outcome o = Uavfarm({"suites", "show", "--clgsce", "/nonexistent", "--json"});
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_THAT(o.err, HasSubstr("--json is not a flag of 'suites'"));
  EXPECT_THAT(o.err, HasSubstr("--clgsce, --set, --suite"));
}

TEST(CliUsageTest, FlagThatDoesNotExistIsAUsageError) {
  for (const CommandCase& c : Cases()) {
    for (const char* spelling : {"--no_such_flag", "--no-such-flag=3", "-no_such_flag"}) {
      const std::vector<std::string> args = {c.name, spelling};
      const Outcome o = Uavfarm(args);
      EXPECT_EQ(o.exit_code, 2) << Describe(args) << "\n" << o.err;
      EXPECT_THAT(o.err, HasSubstr("unknown flag --no_such_flag")) << Describe(args);
    }
  }
  const Outcome bare = Uavfarm({"--no_such_flag"});
  EXPECT_EQ(bare.exit_code, 2);
  EXPECT_THAT(bare.err, HasSubstr("unknown flag --no_such_flag"));
}

TEST(CliUsageTest, UsageErrorsExit2) {
  for (const CommandCase& c : Cases()) {
    for (const std::vector<std::string>& rest : c.usage_errors) {
      std::vector<std::string> args = {c.name};
      args.insert(args.end(), rest.begin(), rest.end());
      const Outcome o = Uavfarm(args);
      EXPECT_EQ(o.exit_code, 2) << Describe(args) << "\nstderr: " << o.err;
      EXPECT_NE(o.err, "") << Describe(args) << ": says why on stderr";
    }
  }
}

TEST(CliUsageTest, NoCommandOrAnUnknownOneIsAUsageError) {
  const Outcome none = Uavfarm({});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.err, StartsWith("usage: uavfarm COMMAND"));
  const Outcome unknown = Uavfarm({"frobnicate"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_THAT(unknown.err, HasSubstr("unknown command 'frobnicate'"));
}

TEST(CliUsageTest, WorkThatFailsExits1) {
  // Well-formed command lines whose work fails: a run that does not exist, a spec that cannot
  // be read.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"episodes", "runs/none"},
        {"run", "missing.textproto", "--dry_run"},
        {"show", "runs/none", "ep"}, {"plot", "runs/none"}}) {
    const Outcome o = Uavfarm(args);
    EXPECT_EQ(o.exit_code, 1) << Describe(args) << "\n" << o.err;
  }
}

TEST(CliUsageTest, FlagSpellingsStillWork) {
  // --flag value, --flag=value, dashes for underscores; the work itself runs (exit 0).
  const Outcome o = Uavfarm({"plan", "--sr-a", "0.2", "--sr_b=0.9", "--tasks", "20",
                             "--simulations=40", "--reps-max", "3"});
  EXPECT_EQ(o.exit_code, 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("0.200 vs 0.900 on 20 tasks"));
  // --noflag for a bool reaches the command (here its own argument check).
  const Outcome resume = Uavfarm({"resume", "--nowatch"});
  EXPECT_EQ(resume.exit_code, 2);
  EXPECT_THAT(resume.err, HasSubstr("usage: uavfarm resume"));
}

TEST(CliUsageTest, VersionStillAnswers) {
  const Outcome o = Uavfarm({"--version"});
  EXPECT_EQ(o.exit_code, 0);
  EXPECT_THAT(o.out, StartsWith("uavfarm"));
}

}  // namespace
}  // namespace uavfarm::testing
