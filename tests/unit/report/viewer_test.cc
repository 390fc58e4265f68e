// The episode viewer's JSON API over real HTTP on 127.0.0.1, and its static site, on the report
// fixture's journal: each table cell's link names exactly the episodes behind its value.
#include "coordinator/viewer/viewer.h"

#include <httplib.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "tests/common/unix_time.h"
#include "tests/unit/report/fixture.h"

namespace uavfarm::report_test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Json = nlohmann::json;

class ViewerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // A directory per test and process: ctest runs these tests in parallel processes.
    dir_ = fs::path(::testing::TempDir()) /
           absl::StrCat("viewer_test_",
                        ::testing::UnitTest::GetInstance()->current_test_info()->name(), "_",
                        getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    fixture_ = MakeFixture("m");
    auto journal = coordinator::Journal::Open((dir_ / "journal.db").string());
    ASSERT_TRUE(journal.ok());
    journal_ = *std::move(journal);
    ASSERT_TRUE(journal_->CreateSweep("golden-1", fixture_.spec, fixture_.episodes, At(1)).ok());
    auto leases = journal_->Lease("w", 1000, At(2), absl::Seconds(600));
    ASSERT_TRUE(leases.ok());
    for (const auto& l : *leases) {
      for (const v1::EpisodeResult& r : fixture_.results) {
        if (r.episode_id() == l.episode.episode_id()) {
          ASSERT_TRUE(journal_->Commit(l.lease_id, r, At(3)).ok());
        }
      }
    }
    ASSERT_TRUE(journal_->FinishIfComplete("golden-1", At(4)).ok());
    coordinator::ViewerOptions options;
    options.port = 0;
    auto server = coordinator::ViewerServer::Start(journal_.get(), "golden-1", options);
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
  }

  Json Get(const std::string& path, int want_status = 200) {
    httplib::Result res = client_->Get(path.c_str());
    EXPECT_TRUE(res) << path;
    if (!res) return Json();
    EXPECT_EQ(res->status, want_status) << path << ": " << res->body;
    return Json::parse(res->body, nullptr, false);
  }

  fs::path dir_;
  Fixture fixture_;
  std::unique_ptr<coordinator::Journal> journal_;
  std::unique_ptr<coordinator::ViewerServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(ViewerTest, EveryLinkedCellNamesTheEpisodesBehindItsValue) {
  Json run = Get("/api/run");
  ASSERT_TRUE(run.is_object());
  EXPECT_EQ(run["counts"]["total"], 48);
  EXPECT_EQ(run["state"], "done");
  EXPECT_EQ(run["headline_cap"], 2);
  ASSERT_TRUE(run["report"].is_object());
  int links = 0;
  for (const Json& table : run["report"]["tables"]) {
    const bool spread = table["label"] == "spread-demo-advanced";
    if (table["label"] != "methods" && table["label"] != "configs-clgsce" && !spread) continue;
    for (const Json& row : table["rows"]) {
      for (size_t c = 0; c < row["cells"].size(); ++c) {
        const Json& cell = row["cells"][c];
        if (!cell.is_object() || !cell.contains("episodes")) continue;
        ++links;
        Json list = Get(absl::StrCat("/api/episodes?", cell["episodes"].get<std::string>()));
        ASSERT_TRUE(list.is_object());
        const Json& episodes = list["episodes"];
        ASSERT_FALSE(episodes.empty()) << cell.dump();
        // The value is over the episodes with a result at the cap; the link also lists those
        // that failed to run, which a researcher looking behind the cell needs to see.
        double successes = 0, completeness = 0, scored = 0;
        for (const Json& e : episodes) {
          if (e["success"].is_null()) {
            EXPECT_EQ(e["status"], "failed") << e.dump();
            continue;
          }
          ++scored;
          successes += e["success"].get<bool>() ? 1 : 0;
          completeness += e["completeness"].get<double>();
        }
        const std::string header = table["columns"][c]["header"];
        if (header == "SR" || header == "Completeness") {
          const double mean = (header == "SR" ? successes : completeness) / scored;
          EXPECT_NEAR(mean, cell["value"].get<double>(), 1e-9) << table["label"] << " " << cell.dump();
        } else if (header == "Std") {  // Per task: the sample std of its repetitions.
          double sum_sq = 0;
          const double mean = completeness / scored;
          for (const Json& e : episodes) {
            if (!e["completeness"].is_null()) {
              sum_sq += std::pow(e["completeness"].get<double>() - mean, 2);
            }
          }
          EXPECT_NEAR(std::sqrt(sum_sq / (scored - 1)), cell["value"].get<double>(), 1e-9)
              << table["label"] << " " << cell.dump();
        }
      }
    }
  }
  EXPECT_GE(links, 8 + 2 * 4 * 3);  // methods, configs, and the spread of 3 methods x 4 tasks.
}

// The list reads result summaries without parsing iterations; they must say what a full parse
// says.
void ExpectSummariesAgree(coordinator::Journal& journal) {
  absl::StatusOr<std::vector<coordinator::ResultSummary>> summaries =
      journal.ResultSummaries("golden-1");
  absl::StatusOr<std::vector<v1::EpisodeResult>> results = journal.Results("golden-1");
  ASSERT_TRUE(summaries.ok() && results.ok());
  ASSERT_EQ(summaries->size(), results->size());
  for (size_t i = 0; i < results->size(); ++i) {
    const v1::EpisodeResult& r = (*results)[i];
    const coordinator::ResultSummary& s = (*summaries)[i];
    EXPECT_EQ(s.episode_id, r.episode_id());
    EXPECT_EQ(s.status, r.status());
    EXPECT_EQ(s.failure_reason, r.failure_reason());
    ASSERT_EQ(s.iterations.size(), static_cast<size_t>(r.iterations_size())) << r.episode_id();
    for (int k = 0; k < r.iterations_size(); ++k) EXPECT_EQ(s.iterations[k], r.iterations(k).iteration());
    ASSERT_EQ(s.caps.size(), static_cast<size_t>(r.caps_size()));
    for (int k = 0; k < r.caps_size(); ++k) EXPECT_EQ(s.caps[k].SerializeAsString(), r.caps(k).SerializeAsString());
  }
}

TEST_F(ViewerTest, ResultSummariesAgreeWithTheFullResults) {
  ExpectSummariesAgree(*journal_);
  // A journal written before summaries were stored: they come from the whole results.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir_ / "journal.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "DELETE FROM result_summaries", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  ExpectSummariesAgree(*journal_);
}

TEST_F(ViewerTest, AnEpisodeDocumentHasItsIterationsFlightAndActions) {
  Json ep = Get("/api/episode?id=gsce%2Fdemo%2Fadvanced%2F2%2Fr1%2Fconfig-");
  ASSERT_TRUE(ep.is_object());
  EXPECT_EQ(ep["episode_id"], "golden-gsce-t2-r0");
  EXPECT_EQ(ep["task"]["ground_truth"].size(), 4u);
  ASSERT_EQ(ep["iterations"].size(), 1u);
  EXPECT_EQ(ep["schema"], "uavfarm.episode.v1");  // The export's object, as `export` writes it.
  const Json& it = ep["iterations"][0];
  EXPECT_EQ(it["verdict"], nullptr);  // Open loop: nothing judged.
  // Four flown actions, the fourth 3 m off: a mismatch, and expected 4 missed.
  ASSERT_EQ(it["actions"].size(), 5u) << it["actions"].dump();
  EXPECT_EQ(it["actions"][3]["status"], "mismatch");
  EXPECT_TRUE(it["actions"][3]["after"].is_array());  // Where the figure draws its marker.
  EXPECT_EQ(it["actions"][4]["status"], "missed");
  EXPECT_EQ(it["actions"][4]["expected_index"], 4);
  EXPECT_FALSE(it["flight"]["skill_calls"].empty());
  // A hash-id prefix works; an unknown episode and a bad filter are errors in JSON.
  EXPECT_EQ(Get("/api/episode?id=golden-clgsce-c4-t1-r2")["key"], "clgsce/demo/advanced/1/r3/config-4");
  EXPECT_THAT(Get("/api/episode?id=nope", 404)["error"].get<std::string>(), HasSubstr("no episode 'nope'"));
  EXPECT_THAT(Get("/api/episodes?colour=red", 400)["error"].get<std::string>(),
              HasSubstr("unknown filter 'colour'"));
  EXPECT_EQ(Get("/api/episodes?method=clgsce&config=4&task=advanced%2F1")["episodes"].size(), 3u);
}

TEST_F(ViewerTest, ServesItsPageFromTheBinary) {
  httplib::Result page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_THAT(page->body, HasSubstr("<script src=\"viewer.js\"></script>"));
  httplib::Result script = client_->Get("/viewer.js");
  ASSERT_TRUE(script);
  EXPECT_THAT(script->get_header_value("Content-Type"), HasSubstr("javascript"));
  EXPECT_THAT(script->body, HasSubstr("function renderEpisode"));
  // No page asks anything of another host: everything it loads is relative.
  EXPECT_FALSE(absl::StrContains(page->body, "http://") || absl::StrContains(page->body, "https://"));
  EXPECT_FALSE(absl::StrContains(script->body, "https://"));
}

// A running sweep's page follows it: every request reads the journal as it is now.
TEST(ViewerRunningSweepTest, TheApiFollowsARunningSweep) {
  const fs::path dir = fs::path(::testing::TempDir()) / absl::StrCat("viewer_running_", getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  Fixture f = MakeFixture("m");
  auto journal = coordinator::Journal::Open((dir / "journal.db").string());
  ASSERT_TRUE(journal.ok());
  ASSERT_TRUE((*journal)->CreateSweep("golden-1", f.spec, f.episodes, At(1)).ok());
  coordinator::ViewerOptions options;
  options.port = 0;
  auto server = coordinator::ViewerServer::Start(journal->get(), "golden-1", options);
  ASSERT_TRUE(server.ok());
  httplib::Client client("127.0.0.1", (*server)->port());
  auto done = [&client] {
    httplib::Result res = client.Get("/api/run");
    return res ? Json::parse(res->body)["counts"]["done"].get<int>() : -1;
  };
  EXPECT_EQ(done(), 0);
  auto leases = (*journal)->Lease("w", 2, At(2), absl::Seconds(600));
  ASSERT_TRUE(leases.ok() && leases->size() == 2u);
  for (const auto& l : *leases) {
    for (const v1::EpisodeResult& r : f.results) {
      if (r.episode_id() == l.episode.episode_id() && r.status() == v1::EPISODE_DONE) {
        ASSERT_TRUE((*journal)->Commit(l.lease_id, r, At(3)).ok());
      }
    }
  }
  EXPECT_EQ(done(), 2);
  httplib::Result run = client.Get("/api/run");
  ASSERT_TRUE(run);
  EXPECT_EQ(Json::parse(run->body)["state"], "running");
  EXPECT_EQ(run->get_header_value("Cache-Control"), "no-store");
}

TEST_F(ViewerTest, TheStaticSiteHoldsTheRunAndEveryEpisode) {
  const fs::path site = dir_ / "site";
  absl::StatusOr<int> written = coordinator::WriteStaticViewer(*journal_, "golden-1", site.string());
  ASSERT_TRUE(written.ok()) << written.status();
  EXPECT_EQ(*written, 48);
  for (const char* file : {"index.html", "viewer.js", "viewer.css", "data/run.js"}) {
    EXPECT_TRUE(fs::is_regular_file(site / file)) << file;
  }
  std::ifstream in(site / "data" / "run.js");
  std::stringstream text;
  text << in.rdbuf();
  const std::string prefix = "window.UAVFARM_STATIC = ";
  ASSERT_TRUE(absl::StartsWith(text.str(), prefix));
  std::string body = text.str().substr(prefix.size());
  body = body.substr(0, body.rfind(';'));
  Json data = Json::parse(body, nullptr, false);
  ASSERT_TRUE(data.is_object());
  EXPECT_EQ(data["run"]["sweep_id"], "golden-1");
  EXPECT_EQ(data["lists"]["0"]["episodes"].size(), 48u);
  int files = 0;
  for (const auto& entry : fs::directory_iterator(site / "data" / "episodes")) files += entry.is_regular_file();
  EXPECT_EQ(files, 48);
}

}  // namespace
}  // namespace uavfarm::report_test
