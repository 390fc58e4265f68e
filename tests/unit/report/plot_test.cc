// Flight-path plots of one episode, and the `uavfarm plot` / `uavfarm plan` commands.
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "coordinator/episode_key.h"
#include "coordinator/episode_plot.h"
#include "coordinator/journal.h"
#include "gmock/gmock.h"
#include "nlohmann/json.hpp"
#include "gtest/gtest.h"
#include "tests/common/unix_time.h"
#include "tests/unit/report/command.h"
#include "tests/unit/report/fixture.h"
#include "tests/unit/report/svg_text_boxes.h"
#include "tests/unit/report/xml_util.h"

namespace uavfarm::report_test {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;
using testing_xml::XmlDoc;

const v1::EpisodeSpec& Spec(const Fixture& f, const std::string& id) {
  for (const auto& e : f.episodes) {
    if (e.episode_id() == id) return e;
  }
  ADD_FAILURE() << "no episode " << id;
  return f.episodes.front();
}

const v1::EpisodeResult& Result(const Fixture& f, const std::string& id) {
  for (const auto& r : f.results) {
    if (r.episode_id() == id) return r;
  }
  ADD_FAILURE() << "no result " << id;
  return f.results.front();
}

// gsce, task 2 (4 actions), repetition 0: the last action is 3 m off.
constexpr char kEpisode[] = "golden-gsce-t2-r0";

TEST(EpisodePlotTest, FlownAndGroundTruthPathsWithTheMismatchHighlighted) {
  Fixture f = MakeFixture("m");
  absl::StatusOr<scoring::FlightPathPlot> plot =
      coordinator::EpisodeFlightPlot(Spec(f, kEpisode), Result(f, kEpisode));
  ASSERT_TRUE(plot.ok()) << plot.status();
  ASSERT_EQ(plot->paths.size(), 2u);
  const scoring::FlightPath& truth = plot->paths[0];
  const scoring::FlightPath& flown = plot->paths[1];
  EXPECT_TRUE(truth.reference);
  EXPECT_EQ(flown.name, "flown (iteration 0)");
  ASSERT_EQ(truth.points.size(), 5u);  // Start + 4 transitions.
  EXPECT_DOUBLE_EQ(truth.points.back().x, 10);
  EXPECT_DOUBLE_EQ(truth.points.back().y, 10);
  EXPECT_DOUBLE_EQ(truth.points.back().z, -10);
  ASSERT_EQ(flown.actions.size(), 4u);
  std::vector<bool> mismatch;
  for (const auto& a : flown.actions) mismatch.push_back(a.mismatch);
  EXPECT_THAT(mismatch, ElementsAre(false, false, false, true));
  EXPECT_THAT(flown.actions[3].tooltip, HasSubstr("MISMATCH, expected [0.0, 5.0, 0.0, 90]"));
  EXPECT_TRUE(truth.actions[3].mismatch);
  EXPECT_THAT(plot->notes[0], HasSubstr("3 of 4 expected actions matched (completeness 75.0%)"));

  absl::StatusOr<std::string> svg = scoring::RenderFlightPaths(*plot);
  ASSERT_TRUE(svg.ok());
  XmlDoc doc(*svg);
  ASSERT_TRUE(doc.ok());
  EXPECT_EQ(doc.Count("//s:circle[@class='action mismatch']"), 2u);  // Once per panel.
  EXPECT_EQ(doc.Count("//s:circle[@class='action']"), 6u);
  EXPECT_EQ(doc.Count("//s:rect[@class='action mismatch']"), 2u);
}

// The headings the arrows of one path in the top-down panel point in, read off their geometry
// (0 = up = north, 90 = right = east).
std::vector<int> ArrowHeadings(const XmlDoc& doc, const std::string& series) {
  const std::string arrows = absl::StrCat("//s:g[@data-series='", series,
                                          "'][@data-panel='panel-top']/s:g[@class='heading']");
  std::vector<int> headings;
  for (size_t k = 1; k <= doc.Count(arrows); ++k) {
    const std::string line = absl::StrCat("(", arrows, ")[", k, "]/s:line");
    auto at = [&](const char* a) { return std::stod(doc.Select(line + "/@" + a)[0]); };
    const double deg = std::atan2(at("x2") - at("x1"), at("y1") - at("y2")) * 180 / M_PI;
    headings.push_back((static_cast<int>(std::lround(deg)) + 360) % 360);
  }
  return headings;
}

TEST(EpisodePlotTest, AWrongTurnShowsAsArrowsPointingAwayFromTheExpectedOnes) {
  Fixture f = MakeFixture("m");
  // Task 2 asks for north 5, east 5 turning +90, north 5, east 5 turning +90. This flight visits
  // the same positions but turns -90 each time: from above the paths are the same staircase.
  v1::EpisodeResult wrong = Result(f, kEpisode);
  for (v1::IterationRecord& it : *wrong.mutable_iterations()) {
    it.clear_trace();
    it.clear_scored_actions();
    Fly(&it, {Move(5, 0, 0, 0), Move(0, 5, 0, -90), Move(5, 0, 0, 0), Move(0, 5, 0, -90)});
  }
  absl::StatusOr<scoring::FlightPathPlot> plot =
      coordinator::EpisodeFlightPlot(Spec(f, kEpisode), wrong);
  ASSERT_TRUE(plot.ok()) << plot.status();
  const scoring::FlightPath& truth = plot->paths[0];
  const scoring::FlightPath& flown = plot->paths[1];
  // Expected headings: the start's plus the turns so far; flown ones: the calls' end states.
  std::vector<double> truth_yaw, flown_yaw;
  for (const auto& p : truth.headings) truth_yaw.push_back(p.yaw);
  for (const auto& p : flown.headings) flown_yaw.push_back(p.yaw);
  EXPECT_THAT(truth_yaw, ElementsAre(0, 90, 90, 180));
  EXPECT_THAT(flown_yaw, ElementsAre(0, 270, 270, 180));
  EXPECT_DOUBLE_EQ(truth.points.back().yaw, 180);
  EXPECT_DOUBLE_EQ(flown.points.back().yaw, 180);

  absl::StatusOr<std::string> svg = scoring::RenderFlightPaths(*plot);
  ASSERT_TRUE(svg.ok()) << svg.status();
  XmlDoc doc(*svg);
  ASSERT_TRUE(doc.ok());
  // The positions agree; the arrows after the first wrong turn point the opposite way.
  EXPECT_THAT(ArrowHeadings(doc, "ground truth"), ElementsAre(0, 90, 90, 180));
  EXPECT_THAT(ArrowHeadings(doc, flown.name), ElementsAre(0, 270, 270, 180));
  // And the two turns are flagged, on the flown dots and on the expected squares.
  const std::string top_flown =
      absl::StrCat("//s:g[@data-series='", flown.name, "'][@data-panel='panel-top']");
  EXPECT_THAT(doc.Select(top_flown + "/s:circle[@class='action mismatch']/s:title"),
              ElementsAre(HasSubstr("action 2: [0.0, 5.0, 0.0, -90], heading 270 MISMATCH"),
                          HasSubstr("action 4: [0.0, 5.0, 0.0, -90], heading 180 MISMATCH")));
  EXPECT_EQ(doc.Count("//s:g[@data-series='ground truth'][@data-panel='panel-top']"
                      "/s:rect[@class='action mismatch']"),
            2u);
  EXPECT_THAT(
      doc.Select("//s:g[@class='labels'][@data-panel='panel-top']/s:text[@font-weight='bold']"),
      ElementsAre("E2", "E4", "2", "4"));
  EXPECT_THAT(plot->notes[0], HasSubstr("2 of 4 expected actions matched"));
}

TEST(EpisodePlotTest, NoFigureHasClippedOrOverprintedText) {
  Fixture f = MakeFixture("m");
  int drawn = 0;
  for (size_t i = 0; i < f.episodes.size(); ++i) {
    v1::EpisodeSpec spec = f.episodes[i];
    if (i % 5 == 0) {  // Long task texts wrap under the figure.
      std::string text;
      while (text.size() < 700) text += "Fly north five meters, then turn right and climb. ";
      spec.mutable_task()->set_text(text);
    }
    absl::StatusOr<scoring::FlightPathPlot> plot =
        coordinator::EpisodeFlightPlot(spec, f.results[i]);
    if (!plot.ok()) continue;  // The failed episode has no iteration to draw.
    absl::StatusOr<std::string> svg = scoring::RenderFlightPaths(*plot);
    ASSERT_TRUE(svg.ok()) << svg.status();
    XmlDoc doc(*svg);
    ASSERT_TRUE(doc.ok());
    EXPECT_THAT(testing_xml::TextLayoutProblems(doc), ::testing::IsEmpty()) << spec.episode_id();
    ++drawn;
  }
  EXPECT_EQ(drawn, static_cast<int>(f.episodes.size()) - 1);
}

TEST(EpisodePlotTest, ATruncatedReplyIsNotedUnderThePlot) {
  Fixture f = MakeFixture("m");
  auto note_of = [&](const v1::EpisodeResult& r) {
    absl::StatusOr<scoring::FlightPathPlot> plot =
        coordinator::EpisodeFlightPlot(Spec(f, kEpisode), r);
    EXPECT_TRUE(plot.ok()) << plot.status();
    std::string cut;
    for (const std::string& n : plot->notes) {
      if (n.find("token limit") != std::string::npos) cut = n;
    }
    return cut;
  };
  EXPECT_EQ(note_of(Result(f, kEpisode)), "");
  v1::EpisodeResult cut = Result(f, kEpisode);
  for (v1::IterationRecord& it : *cut.mutable_iterations()) it.set_generator_truncated(true);
  EXPECT_EQ(note_of(cut),
            "The generator's reply was cut off at the token limit (finish reason \"length\").");
}

TEST(EpisodePlotTest, MissingIterationsAreClearErrors) {
  Fixture f = MakeFixture("m");
  EXPECT_EQ(coordinator::EpisodeFlightPlot(Spec(f, kEpisode), Result(f, kEpisode), 5)
                .status()
                .code(),
            absl::StatusCode::kNotFound);
  v1::EpisodeResult empty;
  empty.set_episode_id("x");
  empty.set_failure_reason("gateway unavailable");
  auto s = coordinator::EpisodeFlightPlot(Spec(f, kEpisode), empty);
  EXPECT_EQ(s.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(s.status().message(), HasSubstr("gateway unavailable"));
}

// A run directory RUN_ROOT/golden whose journal holds the fixture's sweep "golden-1" with every
// result committed.
void WriteFixtureRun(const Fixture& f, const fs::path& run) {
  fs::remove_all(run.parent_path());
  fs::create_directories(run);
  auto journal = coordinator::Journal::Open((run / "journal.db").string());
  ASSERT_TRUE(journal.ok());
  ASSERT_TRUE((*journal)->CreateSweep("golden-1", f.spec, f.episodes, At(1)).ok());
  auto leases = (*journal)->Lease("w", 1000, At(2), absl::Seconds(600));
  ASSERT_TRUE(leases.ok());
  for (const auto& l : *leases) {
    ASSERT_TRUE((*journal)->Commit(l.lease_id, Result(f, l.episode.episode_id()), At(3)).ok());
  }
}

TEST(PlotCommandTest, DrawsAnEpisodeFromTheRunJournal) {
  const fs::path run = fs::path(::testing::TempDir()) / "plot_cmd" / "golden";
  Fixture f = MakeFixture("m");
  WriteFixtureRun(f, run);
  const std::string out = (run / "e.svg").string();
  CommandRun r = Uavfarm(absl::StrCat("plot ", run.string(), " --episode ", kEpisode, " --out ", out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out);
  std::stringstream svg;
  svg << in.rdbuf();
  XmlDoc doc(svg.str());
  ASSERT_TRUE(doc.ok());
  EXPECT_THAT(doc.Select("//s:g[@class='series']/@data-series"),
              ElementsAre("ground truth", "flown (iteration 0)", "ground truth",
                          "flown (iteration 0)"));
  // Named by its readable key (or an id prefix); default output: RUN/plots/<key, / as _>.svg.
  const std::string key = coordinator::EpisodeKey(Spec(f, kEpisode), false);
  EXPECT_EQ(key, "gsce/demo/advanced/2/r1/config-");
  r = Uavfarm(absl::StrCat("plot ", run.string(), " --episode ", key));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::is_regular_file(run / "plots" / "gsce_demo_advanced_2_r1_config-.svg"));
  // "golden-gs" is a prefix of several ids: refused, naming some.
  r = Uavfarm(absl::StrCat("plot ", run.string(), " --episode golden-gs"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("names 12 episodes of sweep golden-1"));

  r = Uavfarm(absl::StrCat("plot ", run.string(), " --episode nope"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("uavfarm plot: no episode 'nope' in"));
  r = Uavfarm(absl::StrCat("plot ", (run / "missing").string(), " --episode x"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("missing: no such run directory or journal file"));
  r = Uavfarm(absl::StrCat("plot ", (run / "plots").string(), " --episode x"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("no journal"));
  // Without --episode: the report is rebuilt from the journal.
  r = Uavfarm(absl::StrCat("plot ", run.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::is_regular_file(run / "report.md"));
  EXPECT_TRUE(fs::is_regular_file(run / "report" / "sr-vs-cap-demo-advanced.svg"));
}

TEST(EpisodesCommandTest, ListsEpisodesByKeyWithFilters) {
  const fs::path run = fs::path(::testing::TempDir()) / "episodes_cmd" / "golden";
  Fixture f = MakeFixture("m");
  WriteFixtureRun(f, run);

  CommandRun r = Uavfarm(absl::StrCat("episodes ", run.string(), " --json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json all = nlohmann::json::parse(r.output, nullptr, false);
  ASSERT_TRUE(all.is_array()) << r.output;
  EXPECT_EQ(all.size(), f.episodes.size());
  EXPECT_EQ(all[0]["key"], "gsce/demo/advanced/1/r1/config-");
  EXPECT_EQ(all[0]["cap"], 2);  // The headline cap: the largest of iteration_caps.

  // The episodes behind one cell: configuration 4 of CLGSCE on task 1, one per repetition.
  r = Uavfarm(absl::StrCat("episodes ", run.string(), " --json --method clgsce --config 4 "
                           "--task advanced/1"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json cell = nlohmann::json::parse(r.output, nullptr, false);
  ASSERT_EQ(cell.size(), 3u) << r.output;
  for (int rep = 0; rep < 3; ++rep) {
    const nlohmann::json& e = cell[rep];
    EXPECT_EQ(e["key"], absl::StrCat("clgsce/demo/advanced/1/r", rep + 1, "/config-4"));
    EXPECT_EQ(e["repetition"], rep + 1);
    const v1::EpisodeResult& result = Result(f, e["episode_id"].get<std::string>());
    EXPECT_EQ(e["completeness"].get<double>(), result.caps(2).completeness());
    EXPECT_EQ(e["tokens"].get<int64_t>(), result.caps(2).tokens());
    EXPECT_EQ(e["status"], "done");
  }

  // The failed episode shows its reason; --failed keeps only what did not succeed.
  r = Uavfarm(absl::StrCat("episodes ", run.string(), " --method self_refine --failed"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::ContainsRegex(
                            "self_refine/demo/advanced/3/r2/config- +failed +- +- +0 .*gateway "
                            "unavailable"));
  EXPECT_THAT(r.output, Not(HasSubstr(" done       1.000")));
  // At cap 0 other episodes fail than at cap 2, and a key names one on every command.
  r = Uavfarm(absl::StrCat("episodes ", run.string(), " --json --failed --cap 0"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json failed0 = nlohmann::json::parse(r.output, nullptr, false);
  for (const nlohmann::json& e : failed0) {
    EXPECT_NE(e["success"], true) << e.dump();
    EXPECT_EQ(e["cap"], 0);
  }
  EXPECT_GT(failed0.size(), 0u);

  EXPECT_EQ(Uavfarm(absl::StrCat("episodes")).exit_code, 2);
  r = Uavfarm(absl::StrCat("episodes no-such-sweep --run_root ", run.parent_path().string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("neither a run directory nor a journal file, nor a sweep id"));
  // RUN may be the sweep id, looked up under the run root.
  r = Uavfarm(absl::StrCat("episodes golden-1 --run_root ", run.parent_path().string(),
                           " --task advanced/4 --method gsce"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("cap 2: 3 of 48 episodes"));
}

// A native suite (hand-written or converted) is validated like the published sets: its ground
// truth flown by the oracle; a transition the skills cannot fly as written fails its task.
TEST(ValidateSuiteCommandTest, ValidatesANativeSuiteFile) {
  const fs::path dir = fs::path(::testing::TempDir()) / "validate_native";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "mine.textproto";
  std::ofstream(file) << R"pb(
    name: "mine"
    tasks { id: "mine/1" text: "Climb 4 m." ground_truth { dz: -4 } start { z: -10 } start_airborne: true }
    tasks { id: "mine/2" text: "Fly 6 m north." ground_truth { dx: 6 } start { z: -10 } start_airborne: true }
  )pb";
  CommandRun r = Uavfarm(absl::StrCat("validate-suite --suite ", file.string()));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 of 2 tasks reach completeness 1.0"));
  // And how close the flown transitions come to the tolerance, per axis.
  EXPECT_THAT(r.output, HasSubstr("margin to the tolerance (tolerance - |flown - truth|) over 2 "
                                  "compared actions"));
  EXPECT_THAT(r.output, HasSubstr("\nworst xyz   1.000 m      0.99"));
  // A suite file that cannot be read fails the work (1); a command line without tasks is a
  // usage error (2).
  r = Uavfarm(absl::StrCat("validate-suite --suite ", (dir / "none.textproto").string()));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  r = Uavfarm("validate-suite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--suite FILE (a native suite)"));
}

TEST(ReportCommandTest, PrintsARunsReportFromItsDirectoryWithoutACoordinator) {
  const fs::path run = fs::path(::testing::TempDir()) / "report_cmd" / "golden";
  Fixture f = MakeFixture("m");
  WriteFixtureRun(f, run);
  // No coordinator listens on port 1: the run directory is read offline.
  CommandRun r = Uavfarm(absl::StrCat("report ", run.string(), " --format json --coordinator 127.0.0.1:1"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("sweep golden-1 has not finished"));  // No stored report yet.
  const size_t json_start = r.output.find('{');
  ASSERT_NE(json_start, std::string::npos);
  nlohmann::json report = nlohmann::json::parse(r.output.substr(json_start), nullptr, false);
  ASSERT_TRUE(report.is_object()) << r.output;
  EXPECT_FALSE(report["tables"].empty());
  r = Uavfarm(absl::StrCat("report ", run.string(), " --format latex"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\\begin{tabular}"));
  r = Uavfarm(absl::StrCat("report ", (run / "nope").string()));
  EXPECT_EQ(r.exit_code, 1);
}

TEST(ShowCommandTest, PrintsAnEpisodesTranscriptWithItsActionTable) {
  const fs::path run = fs::path(::testing::TempDir()) / "show_cmd" / "golden";
  Fixture f = MakeFixture("m");
  WriteFixtureRun(f, run);
  // Task 2, repetition 1 of GSCE flies its 4th action 3 m off: 3 of 4 matched.
  CommandRun r = Uavfarm(absl::StrCat("show ", run.string(), " gsce/demo/advanced/2/r1/config-"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Episode gsce/demo/advanced/2/r1/config-  (id golden-gsce-t2-r0"));
  EXPECT_THAT(r.output, HasSubstr("cap 2: completeness 0.750 (3 of 4), SR 0, from iteration 0"));
  EXPECT_THAT(r.output, HasSubstr("== Iteration 0 "));
  EXPECT_THAT(r.output, Not(HasSubstr("== Iteration 1 ")));  // Open loop: one generation.
  EXPECT_THAT(r.output, HasSubstr("Score: 3 of 4 expected actions matched (completeness 0.750)"));
  EXPECT_THAT(r.output, ::testing::ContainsRegex(
                            R"(  1  \[5\.0, 0\.0, 0\.0, 0\] +\[5\.0, 0\.0, 0\.0, 0\] +matched)"));
  EXPECT_THAT(r.output, ::testing::ContainsRegex(
                            R"(  4  \[3\.0, 5\.0, 0\.0, 90\] +\[0\.0, 5\.0, 0\.0, 90\] +MISMATCH; expected 4 MISSED)"));

  // Without the run: the journals under the run root are searched; a hash id works too.
  r = Uavfarm(absl::StrCat("show golden-clgsce-c4-t1-r2 --run_root ", run.parent_path().string(),
                           " --iteration 1"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Episode clgsce/demo/advanced/1/r3/config-4"));
  EXPECT_THAT(r.output, HasSubstr("== Iteration 1 "));
  EXPECT_THAT(r.output, Not(HasSubstr("== Iteration 0 ")));
  EXPECT_THAT(r.output, HasSubstr("Evaluator reply (m;"));

  r = Uavfarm(absl::StrCat("show ", run.string(), " gsce/demo/advanced/9/r1/config-"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("keys look like: gsce/demo/advanced/1/r1/config-"));
  EXPECT_EQ(Uavfarm("show").exit_code, 2);
}

// --version names the project version, the commit and the build type (Abseil's default said
// "Debug build (NDEBUG not #defined)" on a Release build).
TEST(VersionTest, EveryBinaryNamesItsVersionCommitAndBuildType) {
  for (const char* binary : {"uavfarm", "uavfarm-gateway", "uavfarm-coordinator", "uavfarm-worker"}) {
    const std::string cmd = absl::StrCat(UAVFARM_BIN_DIR, "/", binary, " --version 2>&1");
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    char buf[512];
    std::string out;
    for (size_t n; (n = fread(buf, 1, sizeof(buf), p)) > 0;) out.append(buf, n);
    const int status = pclose(p);
    EXPECT_EQ(WEXITSTATUS(status), 0) << binary;
    EXPECT_THAT(out, ::testing::ContainsRegex(
                         absl::StrCat("^", binary, " — uavfarm [0-9]+\\.[0-9]+\\.[0-9]+ \\(git [^,]+, [A-Za-z ]+\\)")))
        << out;
    EXPECT_THAT(out, Not(HasSubstr("NDEBUG")));
  }
}

// The in-process gateway's line per call stays out of the terminal (it buried the result under
// 480 lines); --eval_log keeps every line.
TEST(EvalAccuracyCommandTest, KeepsTheGatewaysCallLogOffTheTerminal) {
  const fs::path dir = fs::path(::testing::TempDir()) / "eval_accuracy_cmd";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cmd = absl::StrCat(
      UAVFARM_BIN_DIR, "/uavfarm eval-accuracy --clgsce ", UAVFARM_CLGSCE_DIR,
      " --eval_repetitions 1 --eval_log ", (dir / "gateway.log").string(), " > ",
      (dir / "out.md").string(), " 2> ", (dir / "err.txt").string());
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  auto lines = [](const fs::path& path) {
    std::ifstream in(path);
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
  };
  const std::vector<std::string> err = lines(dir / "err.txt");
  ASSERT_EQ(err.size(), 1u) << ::testing::PrintToString(err);
  // One info event of the log naming the count and the file, not a line per call.
  EXPECT_THAT(err[0], HasSubstr("INFO eval-accuracy: gateway calls answered calls=160 log="));
  EXPECT_EQ(lines(dir / "gateway.log").size(), 160u);
  EXPECT_THAT(lines(dir / "out.md"), ::testing::Contains(HasSubstr("| configuration |")));
}

TEST(HelpTest, HelpAskedForGoesToStdoutAndAMissingCommandIsAUsageError) {
  const std::string bin = absl::StrCat(UAVFARM_BIN_DIR, "/uavfarm");
  EXPECT_EQ(std::system((bin + " help 2>/dev/null | grep -q '  episodes '").c_str()), 0);
  EXPECT_EQ(WEXITSTATUS(std::system((bin + " help > /dev/null 2>&1").c_str())), 0);
  EXPECT_EQ(WEXITSTATUS(std::system((bin + " > /dev/null 2>&1").c_str())), 2);
  EXPECT_EQ(WEXITSTATUS(std::system((bin + " nonsense > /dev/null 2>&1").c_str())), 2);
}

TEST(PlanCommandTest, PrintsTheRepetitionsNeeded) {
  CommandRun r = Uavfarm("plan --sr-a 0.85 --sr-b 0.733 --tasks 20 --simulations 1000");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("cluster-t test"));
  EXPECT_THAT(r.output, ::testing::ContainsRegex("Repetitions needed: (9|10|11|12) per task"));
  r = Uavfarm("plan --sr-a 0.85 --sr-b 0.84 --tasks 20 --reps_max 2 --simulations 100");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Not reached"));
  r = Uavfarm("plan --sr-a 0.85 --sr-b 0.733 --tasks 20 --icc 1.5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("icc: 1.5 is outside [0, 1)"));
}

}  // namespace
}  // namespace uavfarm::report_test
