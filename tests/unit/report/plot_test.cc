// Flight-path plots of one episode, and the `uavfarm plot` / `uavfarm plan` commands.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "coordinator/episode_plot.h"
#include "coordinator/journal.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/unit/report/fixture.h"
#include "tests/unit/report/xml_util.h"

namespace uavfarm::report_test {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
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

struct CommandRun {
  int exit_code = -1;
  std::string output;
};

CommandRun Uavfarm(const std::string& args) {
  const std::string cmd = absl::StrCat(UAVFARM_BIN_DIR, "/uavfarm ", args, " 2>&1");
  CommandRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(PlotCommandTest, DrawsAnEpisodeFromTheRunJournal) {
  const fs::path run = fs::path(::testing::TempDir()) / "plot_cmd" / "golden";
  fs::remove_all(run.parent_path());
  fs::create_directories(run);
  Fixture f = MakeFixture("m");
  {
    auto journal = coordinator::Journal::Open((run / "journal.db").string());
    ASSERT_TRUE(journal.ok());
    ASSERT_TRUE((*journal)->CreateSweep("golden-1", f.spec, f.episodes, 1).ok());
    auto leases = (*journal)->Lease("w", 1000, 2, 600);
    ASSERT_TRUE(leases.ok());
    for (const auto& l : *leases) {
      ASSERT_TRUE((*journal)->Commit(l.lease_id, Result(f, l.episode.episode_id()), 3).ok());
    }
  }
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
  // Default output: RUN/plots/<id>.svg.
  r = Uavfarm(absl::StrCat("plot ", run.string(), " --episode ", kEpisode));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::is_regular_file(run / "plots" / absl::StrCat(kEpisode, ".svg")));

  r = Uavfarm(absl::StrCat("plot ", run.string(), " --episode nope"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("uavfarm plot: no episode 'nope' in"));
  r = Uavfarm(absl::StrCat("plot ", (run / "missing").string(), " --episode x"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("no journal"));
  // Without --episode: the report is rebuilt from the journal.
  r = Uavfarm(absl::StrCat("plot ", run.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::is_regular_file(run / "report.md"));
  EXPECT_TRUE(fs::is_regular_file(run / "report" / "sr-vs-cap-demo-advanced.svg"));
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
