// The report page of a journalled sweep, written by the coordinator's finisher.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "coordinator/finisher.h"
#include "coordinator/journal.h"
#include "coordinator/report_page.h"
#include "coordinator/svg_png.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/unix_time.h"
#include "tests/unit/report/fixture.h"

namespace uavfarm::report_test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr double kSubmitted = 1700000000;  // 2023-11-14 22:13:20 UTC.
constexpr double kFinished = 1700000754;

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) /
                       absl::StrCat("report_page_", name, "_",
                                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A journal holding the fixture's sweep with every result committed, and its finished row.
struct Journalled {
  std::unique_ptr<coordinator::Journal> journal;
  coordinator::SweepRow row;
  std::vector<v1::EpisodeResult> results;
};

Journalled Journal(const fs::path& dir, const Fixture& f) {
  Journalled j;
  auto journal = coordinator::Journal::Open((dir / "journal.db").string());
  EXPECT_TRUE(journal.ok()) << journal.status();
  j.journal = *std::move(journal);
  EXPECT_TRUE(j.journal->CreateSweep("golden-1", f.spec, f.episodes, At(kSubmitted)).ok());
  auto leases = j.journal->Lease("w1", 1000, At(kSubmitted + 1), absl::Seconds(600));
  EXPECT_TRUE(leases.ok());
  EXPECT_EQ(leases->size(), f.episodes.size());
  std::map<std::string, std::string> lease_of;
  for (const auto& l : *leases) lease_of[l.episode.episode_id()] = l.lease_id;
  for (const v1::EpisodeResult& r : f.results) {
    EXPECT_TRUE(j.journal->Commit(lease_of[r.episode_id()], r, At(kSubmitted + 2)).ok());
  }
  EXPECT_TRUE(*j.journal->FinishIfComplete("golden-1", At(kFinished)));
  j.row = *j.journal->GetSweep("golden-1");
  j.results = *j.journal->Results("golden-1");
  return j;
}

// Every Markdown link target of the page, relative to the run directory.
std::vector<std::string> Links(const std::string& page) {
  std::vector<std::string> out;
  const std::regex link(R"(\]\(([^)]+)\))");
  for (auto it = std::sregex_iterator(page.begin(), page.end(), link); it != std::sregex_iterator();
       ++it) {
    out.push_back((*it)[1]);
  }
  return out;
}

TEST(ReportPageTest, FinisherWritesAPageThatLinksEveryFileAndOnlyFilesThatExist) {
  const fs::path root = FreshDir("root");
  Fixture f = MakeFixture("gpt-test");
  Journalled j = Journal(root, f);
  coordinator::ArtifactOptions artifacts;
  artifacts.png = false;  // PNGs are tested on their own below.
  auto finisher = coordinator::MakeReportFinisher(root.string(), artifacts);
  ASSERT_TRUE(finisher(j.journal.get(), j.row, j.results).ok());

  const fs::path run = root / "golden";
  const std::string page = Read(run / "report.md");
  EXPECT_THAT(page, StartsWith("# golden: LLM gpt-test, spec golden, seed 7\n"));
  EXPECT_THAT(page, HasSubstr("submitted 2023-11-14 22:13:20 UTC, finished 2023-11-14 22:25:54 "
                              "UTC (12 min 34 s)"));
  EXPECT_THAT(page, HasSubstr("- Totals: 48 episodes (1 failed on every attempt), "));
  EXPECT_THAT(page, HasSubstr(absl::StrCat("`uavfarm submit ", run.string(),
                                           "/report/spec.textproto`")));
  const std::vector<std::string> links = Links(page);
  std::set<std::string> linked(links.begin(), links.end());
  for (const std::string& l : links) EXPECT_TRUE(fs::is_regular_file(run / l)) << l;
  // Every table CSV and figure SVG the report directory holds is linked, and the spec too.
  int svgs = 0, csvs = 0;
  for (const auto& entry : fs::directory_iterator(run / "report")) {
    const std::string rel = absl::StrCat("report/", entry.path().filename().string());
    const std::string ext = entry.path().extension().string();
    if (ext == ".svg" || ext == ".csv" || ext == ".textproto") {
      EXPECT_TRUE(linked.count(rel)) << rel << " is not linked";
      svgs += ext == ".svg";
      csvs += ext == ".csv";
    }
  }
  EXPECT_EQ(svgs, 6);  // No eval-accuracy data: its figure is absent, not linked.
  EXPECT_GE(csvs, 10);
  EXPECT_FALSE(absl::StrContains(page, "eval-accuracy"));
  EXPECT_FALSE(absl::StrContains(page, ".png"));
  // The journal still serves the tables for `uavfarm report`.
  EXPECT_THAT(*j.journal->GetReport("golden-1", "md"), StartsWith("LLM: gpt-test."));
  // The spec copy is what the reproduce command submits: it parses back to the same spec.
  EXPECT_THAT(Read(run / "report/spec.textproto"), HasSubstr("name: \"golden\""));

  // A file that disappears loses its link.
  fs::remove(run / "report/sr-vs-cap-demo-advanced.svg");
  coordinator::ReportPageInfo info;
  info.sweep_id = j.row.sweep_id;
  info.spec = j.row.spec;
  auto report = coordinator::BuildReport(j.row.spec, "golden-1", f.episodes, j.results);
  ASSERT_TRUE(report.ok());
  const std::string again = coordinator::RenderReportPage(*report, info, run.string());
  EXPECT_FALSE(absl::StrContains(again, "sr-vs-cap-demo-advanced.svg"));
  EXPECT_TRUE(absl::StrContains(again, "completeness-vs-cap-demo-advanced.svg"));
}

TEST(ReportPageTest, SyntheticRunsSayItOnTheFirstLine) {
  const fs::path root = FreshDir("synthetic");
  Fixture f = MakeFixture("synthetic-errmodel-1");
  Journalled j = Journal(root, f);
  coordinator::ArtifactOptions artifacts;
  artifacts.png = false;
  ASSERT_TRUE(coordinator::MakeReportFinisher(root.string(), artifacts)(j.journal.get(), j.row,
                                                                         j.results)
                  .ok());
  const std::string page = Read(root / "golden/report.md");
  EXPECT_THAT(page.substr(0, page.find('\n')),
              HasSubstr("SYNTHETIC LLM (synthetic-errmodel-1), spec golden, seed 7"));
}

TEST(ReportPageTest, SameJournalGivesByteIdenticalArtifacts) {
  const fs::path root = FreshDir("determinism");
  Fixture f = MakeFixture("gpt-test");
  Journalled j = Journal(root, f);
  coordinator::ArtifactOptions artifacts;
  artifacts.png = false;
  auto finisher = coordinator::MakeReportFinisher(root.string(), artifacts);
  ASSERT_TRUE(finisher(j.journal.get(), j.row, j.results).ok());
  std::map<std::string, std::string> first;
  for (const auto& e : fs::recursive_directory_iterator(root / "golden")) {
    if (e.is_regular_file()) first[e.path().string()] = Read(e.path());
  }
  ASSERT_TRUE(finisher(j.journal.get(), j.row, j.results).ok());
  for (const auto& [path, content] : first) EXPECT_EQ(Read(path), content) << path;
}

TEST(ReportPageTest, EvalAccuracyBesideTheRunJoinsTheReportAndABrokenOneIsNoted) {
  const fs::path root = FreshDir("eval");
  Fixture f = MakeFixture("gpt-test");
  Journalled j = Journal(root, f);
  fs::create_directories(root / "golden");
  std::ofstream(root / "golden/eval-accuracy.json") << EvalAccuracyJson();
  coordinator::ArtifactOptions artifacts;
  artifacts.png = false;
  auto finisher = coordinator::MakeReportFinisher(root.string(), artifacts);
  ASSERT_TRUE(finisher(j.journal.get(), j.row, j.results).ok());
  std::string page = Read(root / "golden/report.md");
  EXPECT_THAT(page, HasSubstr("](report/eval-accuracy.csv)"));
  EXPECT_THAT(page, HasSubstr("](report/eval-accuracy-bars.svg)"));

  std::ofstream(root / "golden/eval-accuracy.json", std::ios::trunc) << "{\"configurations\": 3}";
  ASSERT_TRUE(finisher(j.journal.get(), j.row, j.results).ok());
  page = Read(root / "golden/report.md");
  EXPECT_THAT(page, HasSubstr("- Note: evaluation accuracy left out: eval-accuracy.json: needs a "
                              "non-empty \"configurations\" array"));
  EXPECT_FALSE(absl::StrContains(page, "](report/eval-accuracy-bars.svg)"));
}

TEST(ReportPageTest, PngsAreRenderedBesideTheSvgsAndLinked) {
  const fs::path root = FreshDir("png");
  Fixture f = MakeFixture("gpt-test");
  Journalled j = Journal(root, f);
  ASSERT_TRUE(coordinator::MakeReportFinisher(root.string())(j.journal.get(), j.row, j.results)
                  .ok());
  const fs::path png = root / "golden/report/sr-vs-cap-demo-advanced.png";
  ASSERT_TRUE(fs::is_regular_file(png));
  const std::string bytes = Read(png);
  EXPECT_THAT(bytes, StartsWith("\x89PNG\r\n\x1a\n"));
  EXPECT_GT(bytes.size(), 5000u);  // A rendered figure, not an empty canvas.
  // The canvas is twice the SVG's size: width and height are big-endian in the IHDR chunk.
  const std::string svg = Read(root / "golden/report/sr-vs-cap-demo-advanced.svg");
  auto be32 = [&](size_t at) {
    return (static_cast<uint32_t>(static_cast<unsigned char>(bytes[at])) << 24) |
           (static_cast<uint32_t>(static_cast<unsigned char>(bytes[at + 1])) << 16) |
           (static_cast<uint32_t>(static_cast<unsigned char>(bytes[at + 2])) << 8) |
           static_cast<uint32_t>(static_cast<unsigned char>(bytes[at + 3]));
  };
  std::smatch size;
  ASSERT_TRUE(std::regex_search(svg, size, std::regex("<svg[^>]* width=\"([0-9.]+)\" height=\"([0-9.]+)\"")));
  EXPECT_EQ(be32(16), std::ceil(2 * std::stod(size[1])));
  EXPECT_EQ(be32(20), std::ceil(2 * std::stod(size[2])));
  EXPECT_THAT(Read(root / "golden/report.md"),
              HasSubstr("[PNG](report/sr-vs-cap-demo-advanced.png)"));
  // Rendering again gives the same bytes (reports are compared byte for byte).
  ASSERT_TRUE(coordinator::MakeReportFinisher(root.string())(j.journal.get(), j.row, j.results)
                  .ok());
  EXPECT_EQ(Read(png), bytes);
  // Without PNGs the old one is gone and the page links the SVG alone.
  coordinator::ArtifactOptions no_png;
  no_png.png = false;
  ASSERT_TRUE(coordinator::MakeReportFinisher(root.string(), no_png)(j.journal.get(), j.row,
                                                                      j.results)
                  .ok());
  EXPECT_FALSE(fs::exists(png));
  EXPECT_FALSE(absl::StrContains(Read(root / "golden/report.md"), ".png"));
}

TEST(SvgPngTest, AnSvgThatDoesNotParseIsAnErrorNamingItsFileAndLeavesNoFile) {
  const fs::path root = FreshDir("png-bad");
  const std::string png = (root / "broken.png").string();
  absl::Status s = coordinator::RenderSvgToPng("<svg this is not xml", png);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()), HasSubstr("broken.png: the SVG does not parse"));
  EXPECT_FALSE(fs::exists(png));
  EXPECT_FALSE(fs::exists(png + ".tmp"));
  // One bad figure among good ones fails alone.
  const std::string good =
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"40\" height=\"30\">"
      "<rect width=\"40\" height=\"30\" fill=\"#336699\"/></svg>";
  std::vector<absl::Status> all = coordinator::RenderFigureCopies(
      {{good, (root / "a").string()}, {"", (root / "b").string()}, {good, (root / "c").string()}});
  ASSERT_EQ(all.size(), 3u);
  EXPECT_TRUE(all[0].ok()) << all[0];
  EXPECT_FALSE(all[1].ok());
  EXPECT_TRUE(all[2].ok()) << all[2];
  for (const char* ext : {".png", ".pdf"}) {
    EXPECT_TRUE(fs::is_regular_file(root / (std::string("a") + ext))) << ext;
    EXPECT_FALSE(fs::exists(root / (std::string("b") + ext))) << ext;
    EXPECT_EQ(Read(root / (std::string("a") + ext)), Read(root / (std::string("c") + ext))) << ext;
  }
}

TEST(SvgPdfTest, APdfIsTheFigureAtItsPrintedSizeWithTheSameBytesEveryTime) {
  const fs::path root = FreshDir("pdf");
  // 960 x 480 CSS pixels = 10 x 5 in = 720 x 360 pt.
  const std::string svg =
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"960\" height=\"480\">"
      "<rect width=\"960\" height=\"480\" fill=\"#ffffff\"/>"
      "<text x=\"40\" y=\"100\" font-size=\"40\">SYNTHETIC LLM</text></svg>";
  const std::string a = (root / "a.pdf").string();
  ASSERT_TRUE(coordinator::RenderSvgToPdf(svg, a).ok());
  const std::string bytes = Read(a);
  EXPECT_EQ(bytes.substr(0, 5), "%PDF-");
  EXPECT_FALSE(absl::StrContains(bytes, "/CreationDate"));  // No clock in the file.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  const std::string b = (root / "b.pdf").string();
  ASSERT_TRUE(coordinator::RenderSvgToPdf(svg, b).ok());
  EXPECT_EQ(Read(b), bytes);
  // The page size and the text, where poppler's tools are installed.
  if (std::system("command -v pdfinfo >/dev/null 2>&1 && command -v pdftotext >/dev/null 2>&1") ==
      0) {
    const std::string info = (root / "info.txt").string();
    ASSERT_EQ(std::system(("pdfinfo '" + a + "' > '" + info + "'").c_str()), 0);
    EXPECT_THAT(Read(info), HasSubstr("720 x 360 pts"));
    const std::string text = (root / "text.txt").string();
    ASSERT_EQ(std::system(("pdftotext '" + a + "' '" + text + "'").c_str()), 0);
    EXPECT_THAT(Read(text), HasSubstr("SYNTHETIC LLM"));  // Text stays text, not pixels.
  }
  // Bad input: an error naming the file, and no file.
  const std::string bad = (root / "bad.pdf").string();
  absl::Status s = coordinator::RenderSvgToPdf("<svg", bad);
  EXPECT_THAT(std::string(s.message()), HasSubstr("bad.pdf: the SVG does not parse"));
  EXPECT_FALSE(fs::exists(bad));
  EXPECT_FALSE(fs::exists(bad + ".tmp"));
}

}  // namespace
}  // namespace uavfarm::report_test
