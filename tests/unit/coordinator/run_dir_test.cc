// A run directory belongs to one spec (coordinator/run_dir.h), and a report directory holds only
// the current report's files (coordinator/report_page.h).
#include "coordinator/run_dir.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "coordinator/journal.h"
#include "coordinator/planner.h"
#include "coordinator/report_page.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/unix_time.h"

namespace uavfarm::coordinator {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path FreshDir() {
  const fs::path dir = fs::path(::testing::TempDir()) /
                       absl::StrCat("run_dir_",
                                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  return dir;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every file under `dir` (relative path → content).
std::map<std::string, std::string> Files(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = Read(e.path());
  }
  return out;
}

v1::SweepSpec Spec(double budget) {
  v1::SweepSpec spec;
  spec.set_name("paper");
  spec.set_seed(2025);
  spec.set_generator_profile("o3-mini");
  spec.set_budget_usd(budget);
  return spec;
}

// A run directory as `uavfarm run` leaves it: a journal holding `spec`'s sweep, a cache and a
// report page.
void MakeRun(const fs::path& dir, const v1::SweepSpec& spec) {
  fs::create_directories(dir / "report");
  {
    auto journal = Journal::Open((dir / kRunJournalFile).string());
    ASSERT_TRUE(journal.ok()) << journal.status();
    ASSERT_TRUE((*journal)->CreateSweep(SweepIdFor(spec), spec, {}, At(1700000000)).ok());
  }
  std::ofstream(dir / "llm-cache.sqlite") << "cache";
  std::ofstream(dir / "report.md") << "# page";
  std::ofstream(dir / "report/methods.csv") << "a,b";
}

TEST(RunDirTest, AMissingDirectoryIsCreated) {
  const fs::path dir = FreshDir() / "paper";
  ASSERT_TRUE(ClaimRunDir(dir.string(), Spec(20), false).ok());
  EXPECT_TRUE(fs::is_directory(dir));
}

TEST(RunDirTest, TheSameSpecRunsAgainInItsDirectory) {
  const fs::path dir = FreshDir() / "paper";
  MakeRun(dir, Spec(20));
  ASSERT_TRUE(ClaimRunDir(dir.string(), Spec(20), false).ok());
  EXPECT_EQ(Read(dir / "report.md"), "# page");
  EXPECT_EQ(Read(dir / "llm-cache.sqlite"), "cache");
}

TEST(RunDirTest, AnotherSpecOfTheSameNameIsRefusedAndNothingChanges) {
  const fs::path dir = FreshDir() / "paper";
  MakeRun(dir, Spec(20));
  const auto before = Files(dir);
  const absl::Status s = ClaimRunDir(dir.string(), Spec(5), false);
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  const std::string message(s.message());
  EXPECT_THAT(message, HasSubstr(SweepIdFor(Spec(20))));
  EXPECT_THAT(message, HasSubstr(SweepIdFor(Spec(5))));
  EXPECT_THAT(message, HasSubstr("differs in budget_usd)"));
  EXPECT_THAT(message, HasSubstr("--run_root DIR"));
  EXPECT_THAT(message, HasSubstr("another name"));
  EXPECT_THAT(message, HasSubstr("--replace"));
  EXPECT_EQ(Files(dir), before);
}

TEST(RunDirTest, ReplaceDeletesTheOldRunAndStartsAfresh) {
  const fs::path dir = FreshDir() / "paper";
  MakeRun(dir, Spec(20));
  ASSERT_TRUE(ClaimRunDir(dir.string(), Spec(5), true).ok());
  ASSERT_TRUE(fs::is_directory(dir));
  EXPECT_TRUE(fs::is_empty(dir));
  // The replacing run then owns the directory.
  MakeRun(dir, Spec(5));
  EXPECT_TRUE(ClaimRunDir(dir.string(), Spec(5), false).ok());
  EXPECT_FALSE(ClaimRunDir(dir.string(), Spec(20), false).ok());
}

TEST(RunDirTest, ADirectoryWithoutAJournalHoldsNoRunAndIsKept) {
  const fs::path dir = FreshDir() / "paper";
  fs::create_directories(dir);
  std::ofstream(dir / "eval-accuracy.json") << "{}";  // Put there for the report to pick up.
  ASSERT_TRUE(ClaimRunDir(dir.string(), Spec(5), true).ok());
  EXPECT_EQ(Read(dir / "eval-accuracy.json"), "{}");
}

TEST(RunDirTest, DotNamesAreNotRunDirectories) {
  const fs::path root = FreshDir();
  fs::create_directories(root);
  EXPECT_EQ(ClaimRunDir((root / "..").string(), Spec(5), true).code(),
            absl::StatusCode::kInvalidArgument);
}

Report OneTableReport(const std::string& table, const std::string& figure) {
  Report r;
  r.headline = "LLM: test.";
  scoring::Table t;
  t.title = "A table";
  t.label = table;
  t.columns.push_back({"n"});
  t.AddRow({scoring::Cell::Number(1)});
  r.tables.push_back(t);
  r.figures.push_back(
      {figure, "A figure",
       "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"></svg>"});
  return r;
}

TEST(ReportDirTest, EachReportIsWrittenAfreshWithNothingOfTheLastOne) {
  const fs::path run = FreshDir() / "paper";
  ReportPageInfo info;
  info.sweep_id = "paper-1";
  info.spec = Spec(20);
  ArtifactOptions no_png;
  no_png.png = false;
  ASSERT_TRUE(WriteReportArtifacts(OneTableReport("old-table", "old-figure"), info, run.string()).ok());
  ASSERT_TRUE(fs::is_regular_file(run / "report/old-table.csv"));
  ASSERT_TRUE(fs::is_regular_file(run / "report/old-figure.png"));
  std::ofstream(run / "eval-accuracy.json") << "{}";  // Beside the report, not in it.
  // What a crash mid-write would have left.
  fs::create_directories(run / ".report-new/report");
  std::ofstream(run / ".report-new/report/half.csv") << "x";

  ASSERT_TRUE(
      WriteReportArtifacts(OneTableReport("new-table", "new-figure"), info, run.string(), no_png)
          .ok());
  std::map<std::string, std::string> files = Files(run);
  std::vector<std::string> names;
  for (const auto& [name, content] : files) names.push_back(name);
  EXPECT_THAT(names, ::testing::ElementsAre("eval-accuracy.json", "report.md",
                                            "report/new-figure.svg", "report/new-table.csv",
                                            "report/spec.textproto", "report/tables.json",
                                            "report/tables.md", "report/tables.tex"));
  const std::string page = files["report.md"];
  EXPECT_THAT(page, HasSubstr("](report/new-table.csv)"));
  EXPECT_THAT(page, HasSubstr("](report/new-figure.svg)"));
  EXPECT_THAT(page, ::testing::Not(HasSubstr("old-")));
  EXPECT_THAT(page, ::testing::Not(HasSubstr(".report-new")));
  // The reproduce command names the run directory, not where the report was built.
  EXPECT_THAT(page, HasSubstr(absl::StrCat("`uavfarm submit ", run.string(), "/report/spec.textproto`")));
}

}  // namespace
}  // namespace uavfarm::coordinator
