// Labels that never lie: every artifact of a run whose replies came from the synthetic LLM says
// so where a reader meets it (each CSV a column, each figure a visible line, each LaTeX caption,
// each JSON document a field; LLM times are called modelled), and a run against a real model
// carries no such label. And the report's tables.tex compiles with pdflatex, unmodified, within
// the line.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "coordinator/journal.h"
#include "coordinator/report.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/unix_time.h"
#include "tests/unit/report/command.h"
#include "nlohmann/json.hpp"
#include "tests/unit/report/fixture.h"
#include "tests/unit/report/xml_util.h"

namespace uavfarm::report_test {
namespace {

namespace fs = std::filesystem;
using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Not;
using Json = nlohmann::json;
using testing_xml::XmlDoc;

constexpr char kSyntheticModel[] = "synthetic-error-model";
constexpr char kRealModel[] = "gpt-4o-2024-08-06";  // As a replaying or OpenAI gateway reports.

// The commands' standard output only: what the artifacts they print are checked on.
CommandRun UavfarmStdout(const std::string& args) { return Uavfarm(args, false); }

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A directory of this test's own (ctest runs tests side by side).
fs::path TestDir(const std::string& name) {
  const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
  return fs::path(::testing::TempDir()) /
         absl::StrCat("uavfarm_labels_", t->test_suite_name(), "_", t->name(), "_", getpid()) /
         name;
}

// RUN_ROOT/golden: a journal with the fixture's sweep, every result committed, finished.
void WriteRun(const Fixture& f, const fs::path& run) {
  fs::remove_all(run.parent_path());
  fs::create_directories(run);
  auto journal = coordinator::Journal::Open((run / "journal.db").string());
  ASSERT_TRUE(journal.ok()) << journal.status();
  ASSERT_TRUE((*journal)->CreateSweep("golden-1", f.spec, f.episodes, At(1000)).ok());
  auto leases = (*journal)->Lease("w", 1000, At(1001), absl::Seconds(600));
  ASSERT_TRUE(leases.ok());
  for (const auto& l : *leases) {
    for (const v1::EpisodeResult& r : f.results) {
      if (r.episode_id() != l.episode.episode_id()) continue;
      auto outcome = (*journal)->Commit(l.lease_id, r, At(1002));
      ASSERT_TRUE(outcome.ok()) << outcome.status();
    }
  }
  ASSERT_TRUE((*journal)->FinishIfComplete("golden-1", At(1003.5)).ok());
}

// Every file `uavfarm plot RUN` and `uavfarm plot RUN --episode` write, and the exports.
struct Artifacts {
  std::string page;                                   // report.md
  std::vector<std::pair<std::string, std::string>> report_files;  // report/NAME, contents
  std::string episode_svg;
  std::string jsonl, inspect, report_csv, report_json;
};

Artifacts MakeArtifacts(const std::string& model) {
  Artifacts a;
  const fs::path run = TestDir("runs") / "golden";
  WriteRun(MakeFixture(model), run);
  EXPECT_EQ(UavfarmStdout(absl::StrCat("plot ", run.string())).exit_code, 0);
  a.page = ReadFile(run / "report.md");
  for (const auto& entry : fs::directory_iterator(run / "report")) {
    a.report_files.push_back({entry.path().filename().string(), ReadFile(entry.path())});
  }
  std::sort(a.report_files.begin(), a.report_files.end());
  const fs::path episode = TestDir("plots") / "episode.svg";
  fs::create_directories(episode.parent_path());
  EXPECT_EQ(UavfarmStdout(absl::StrCat("plot ", run.string(), " --episode golden-gsce-t2-r0 --out ",
                                 episode.string()))
                .exit_code,
            0);
  a.episode_svg = ReadFile(episode);
  a.jsonl = UavfarmStdout(absl::StrCat("export ", run.string(), " --format jsonl")).output;
  a.inspect = UavfarmStdout(absl::StrCat("export ", run.string(), " --format inspect")).output;
  a.report_csv = UavfarmStdout(absl::StrCat("report ", run.string(), " --format csv")).output;
  a.report_json = UavfarmStdout(absl::StrCat("report ", run.string(), " --format json")).output;
  return a;
}

// The banner lines of an SVG figure (text elements of class "banner").
std::vector<std::string> Banners(const std::string& svg) {
  XmlDoc doc(svg);
  EXPECT_TRUE(doc.ok());
  return doc.Select("//s:text[@class='banner']");
}

TEST(LabelsTest, EveryArtifactOfASyntheticRunSaysSo) {
  const Artifacts a = MakeArtifacts(kSyntheticModel);
  EXPECT_THAT(a.page.substr(0, a.page.find('\n')), HasSubstr("SYNTHETIC LLM"));
  int csvs = 0, svgs = 0, pngs = 0;
  for (const auto& [name, text] : a.report_files) {
    if (absl::EndsWith(name, ".csv")) {
      ++csvs;
      // A column on every record: the CSV travels without title and notes.
      std::vector<std::string> records = absl::StrSplit(text, "\r\n", absl::SkipEmpty());
      ASSERT_FALSE(records.empty()) << name;
      EXPECT_TRUE(absl::StartsWith(records[0], "Provenance,")) << name << ": " << records[0];
      for (size_t r = 1; r < records.size(); ++r) {
        EXPECT_TRUE(absl::StartsWith(records[r], "SYNTHETIC LLM,")) << name << ": " << records[r];
      }
    } else if (absl::EndsWith(name, ".svg")) {
      ++svgs;
      EXPECT_THAT(Banners(text), Contains(HasSubstr("SYNTHETIC LLM"))) << name;
      if (absl::StartsWith(name, "time-vs-cap")) {
        XmlDoc doc(text);
        EXPECT_THAT(doc.Select("//s:text"), Contains("Modelled LLM time per task (s)")) << name;
        EXPECT_THAT(text, HasSubstr("LLM time is modelled")) << name;
      }
    } else if (absl::EndsWith(name, ".png")) {
      ++pngs;  // Rendered from the SVG beside it, banner included (svg_png.h).
    } else if (name == "tables.tex") {
      // In each caption, which is compiled text wherever the table is \input.
      int captions = 0;
      for (absl::string_view line : absl::StrSplit(text, '\n')) {
        if (!absl::StrContains(line, "\\caption{")) continue;
        ++captions;
        EXPECT_THAT(std::string(line), HasSubstr("\\caption{\\textbf{SYNTHETIC LLM}: ")) << line;
      }
      EXPECT_GT(captions, 5);
    } else if (name == "tables.json") {
      const Json doc = Json::parse(text);
      EXPECT_EQ(doc["synthetic"], true);
      for (const Json& t : doc["tables"]) EXPECT_EQ(t["provenance"], "SYNTHETIC LLM") << t["label"];
    } else if (name == "tables.md") {
      EXPECT_TRUE(absl::StartsWith(text, "SYNTHETIC LLM")) << text.substr(0, 80);
      EXPECT_THAT(text, HasSubstr("**SYNTHETIC LLM: Success rate and completeness per method"));
    }
  }
  EXPECT_GT(csvs, 5);
  EXPECT_GT(svgs, 3);
  EXPECT_EQ(pngs, svgs);
  // The caps tables call the latency modelled too.
  bool caps_table = false;
  for (const auto& [name, text] : a.report_files) {
    if (!absl::StartsWith(name, "caps-")) continue;
    caps_table = true;
    EXPECT_THAT(text.substr(0, text.find('\r')), HasSubstr("Modelled LLM time / task (s)"));
  }
  EXPECT_TRUE(caps_table);

  EXPECT_THAT(Banners(a.episode_svg), Contains(HasSubstr("SYNTHETIC LLM")));
  int episodes = 0;
  for (absl::string_view line : absl::StrSplit(a.jsonl, '\n', absl::SkipEmpty())) {
    const Json e = Json::parse(line);
    if (e["iterations"].empty()) continue;  // Failed before any reply: nothing came from an LLM.
    EXPECT_EQ(e["synthetic"], true) << e["key"];
    ++episodes;
  }
  EXPECT_GT(episodes, 0);
  const Json log = Json::parse(a.inspect);
  EXPECT_THAT(log["eval"]["tags"], Contains("synthetic"));
  EXPECT_EQ(log["eval"]["metadata"]["synthetic"], true);
  EXPECT_THAT(a.report_csv, HasSubstr("Provenance,"));
  EXPECT_EQ(Json::parse(a.report_json)["synthetic"], true);
}

// A run against a real model (what a replaying or OpenAI-compatible gateway reports) carries
// none of those labels.
TEST(LabelsTest, ARealModelsRunCarriesNoSyntheticLabel) {
  const Artifacts a = MakeArtifacts(kRealModel);
  auto no_label = [](const std::string& what, const std::string& text) {
    EXPECT_THAT(text, Not(HasSubstr("SYNTHETIC"))) << what;
    EXPECT_THAT(text, Not(HasSubstr("Provenance"))) << what;
    EXPECT_THAT(text, Not(HasSubstr("odelled"))) << what;
    EXPECT_THAT(text, Not(HasSubstr("\"provenance\""))) << what;
    EXPECT_THAT(text, Not(HasSubstr("class=\"banner\""))) << what;
  };
  no_label("report.md", a.page);
  EXPECT_THAT(a.page.substr(0, a.page.find('\n')), HasSubstr(kRealModel));
  int svgs = 0;
  for (const auto& [name, text] : a.report_files) {
    if (absl::EndsWith(name, ".png")) continue;
    no_label(name, text);
    svgs += absl::EndsWith(name, ".svg");
  }
  EXPECT_GT(svgs, 3);
  no_label("episode plot", a.episode_svg);
  no_label("report --format csv", a.report_csv);
  EXPECT_EQ(Json::parse(a.report_json)["synthetic"], false);
  int episodes = 0;
  for (absl::string_view line : absl::StrSplit(a.jsonl, '\n', absl::SkipEmpty())) {
    EXPECT_EQ(Json::parse(line)["synthetic"], false);
    ++episodes;
  }
  EXPECT_GT(episodes, 0);
  const Json log = Json::parse(a.inspect);
  EXPECT_THAT(log["eval"]["tags"], Not(Contains("synthetic")));
  EXPECT_EQ(log["eval"]["metadata"]["synthetic"], false);
}

// An evaluation-accuracy result from the synthetic evaluator is labelled even in a real run.
TEST(LabelsTest, ASyntheticEvalAccuracyResultIsLabelledInARealRun) {
  Fixture f = MakeFixture(kRealModel);
  std::string text = EvalAccuracyJson();
  text.replace(text.find("\"eval-model\""), 12, "\"synthetic-evaluator\"");
  absl::StatusOr<coordinator::EvalAccuracyData> eval =
      coordinator::ParseEvalAccuracyJson(text, "eval.json");
  ASSERT_TRUE(eval.ok()) << eval.status();
  coordinator::ReportExtras extras;
  extras.eval_accuracy = &*eval;
  absl::StatusOr<coordinator::Report> report =
      coordinator::BuildReport(f.spec, "golden-1", f.episodes, f.results, extras);
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_FALSE(report->synthetic);
  for (const scoring::Table& t : report->tables) {
    EXPECT_EQ(t.provenance, t.label == "eval-accuracy" ? "SYNTHETIC LLM" : "") << t.label;
  }
  for (const coordinator::Figure& fig : report->figures) {
    EXPECT_EQ(Banners(fig.svg).size(), fig.label == "eval-accuracy-bars" ? 1u : 0u) << fig.label;
  }
}

// --- tables.tex and pdflatex --------------------------------------------------------------

bool HaveCommand(const std::string& name) {
  return Shell(absl::StrCat("command -v ", name, " >/dev/null 2>&1 && echo yes")).output == "yes\n";
}

struct LatexRun {
  int exit_code = -1;
  std::string log;
  std::string text;  // pdftotext of the PDF, when pdftotext is installed.
};

// Compiles `tables` \input into the standard article with booktabs only.
LatexRun CompileTables(const std::string& tables, const fs::path& dir) {
  fs::create_directories(dir);
  std::ofstream(dir / "tables.tex", std::ios::binary) << tables;
  std::ofstream(dir / "paper.tex", std::ios::binary)
      << "\\documentclass{article}\n\\usepackage{booktabs}\n\\begin{document}\n"
         "\\input{tables}\n\\end{document}\n";
  LatexRun r;
  const CommandRun rc = Shell(absl::StrCat(
      "cd '", dir.string(), "' && pdflatex -interaction=nonstopmode -halt-on-error paper.tex "
      ">/dev/null 2>&1"));
  r.exit_code = rc.exit_code;
  r.log = ReadFile(dir / "paper.log");
  if (HaveCommand("pdftotext")) {
    r.text = Shell(absl::StrCat("pdftotext -layout '", (dir / "paper.pdf").string(), "' -"))
                 .output;
  }
  return r;
}

// "Overfull \hbox (12.3pt too wide)" lines over 1 pt, floats too large for a page, and every
// error line ("! ...").
std::vector<std::string> LatexProblems(const std::string& log) {
  std::vector<std::string> problems;
  const std::regex overfull(R"(Overfull \\hbox \(([0-9.]+)pt too wide\))");
  for (absl::string_view line : absl::StrSplit(log, '\n')) {
    const std::string l(line);
    std::smatch m;
    if (std::regex_search(l, m, overfull) && std::stod(m[1]) > 1.0) problems.push_back(l);
    if (absl::StartsWith(l, "! ")) problems.push_back(l);
    // A float taller than the page is pushed to the end of the document.
    if (absl::StrContains(l, "Float too large for page")) problems.push_back(l);
  }
  return problems;
}

coordinator::Report FullReport(const std::string& model) {
  Fixture f = MakeFixture(model);
  absl::StatusOr<coordinator::EvalAccuracyData> eval =
      coordinator::ParseEvalAccuracyJson(EvalAccuracyJson(), "eval-accuracy.json");
  EXPECT_TRUE(eval.ok()) << eval.status();
  coordinator::ReportExtras extras;
  extras.eval_accuracy = &*eval;
  absl::StatusOr<coordinator::Report> report =
      coordinator::BuildReport(f.spec, "golden-1", f.episodes, f.results, extras);
  EXPECT_TRUE(report.ok()) << report.status();
  return report.ok() ? *std::move(report) : coordinator::Report{};
}

TEST(LatexTest, TablesTexCompilesWithPdflatexWithinTheLine) {
  if (!HaveCommand("pdflatex")) {
    GTEST_SKIP() << "pdflatex is not installed (Debian: texlive-latex-base, "
                    "texlive-latex-recommended; scripts/setup-deps installs them)";
  }
  for (const char* model : {kSyntheticModel, kRealModel}) {
    const coordinator::Report report = FullReport(model);
    ASSERT_FALSE(report.tables.empty());
    absl::StatusOr<std::string> tex = coordinator::RenderReport(report, "latex");
    ASSERT_TRUE(tex.ok()) << tex.status();
    const LatexRun run = CompileTables(*tex, TestDir(model));
    EXPECT_EQ(run.exit_code, 0) << model;
    EXPECT_THAT(LatexProblems(run.log), ::testing::IsEmpty()) << model;
    if (run.text.empty()) continue;  // No pdftotext: the captions are checked above.
    // The label is printed, not a comment: it is in the PDF's text.
    if (model == std::string(kSyntheticModel)) {
      EXPECT_THAT(run.text, HasSubstr("SYNTHETIC LLM: Success rate and completeness per method"));
    } else {
      EXPECT_THAT(run.text, Not(HasSubstr("SYNTHETIC")));
      EXPECT_THAT(run.text, HasSubstr("Success rate and completeness per method"));
    }
  }
}

}  // namespace
}  // namespace uavfarm::report_test
