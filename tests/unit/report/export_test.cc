// `uavfarm export RUN --format jsonl|inspect`: every episode of a run with all its iterations as
// JSON Lines, and the run as an Inspect AI evaluation log checked against a JSON Schema of the
// fields it uses (data/inspect_evallog_subset.schema.json) with Debian's python3-jsonschema.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "coordinator/episode_key.h"
#include "coordinator/export.h"
#include "coordinator/journal.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/unix_time.h"
#include "tests/unit/report/command.h"
#include "nlohmann/json.hpp"
#include "tests/unit/report/fixture.h"

namespace uavfarm::report_test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Json = nlohmann::json;

// A directory of this test's own: ctest may run the tests of this file side by side, and other
// processes may run the same test at once.
fs::path TestDir(const std::string& name) {
  const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
  return fs::path(::testing::TempDir()) /
         absl::StrCat("uavfarm_export_", t->test_suite_name(), "_", t->name(), "_", getpid()) / name;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The fixture with the methods' evaluator kinds set as the planner resolves them, and the
// closed-loop methods' verdicts and feedback filled in, so the export's conversation has every
// kind of turn: open loop (gsce), self-evaluation (self_refine), separate evaluator (clgsce).
Fixture ExportFixture() {
  Fixture f = MakeFixture("m");
  for (v1::EpisodeSpec& e : f.episodes) {
    const std::string& m = e.method().name();
    e.mutable_method()->set_evaluator(m == "gsce"          ? v1::EVALUATOR_NONE
                                      : m == "self_refine" ? v1::EVALUATOR_SELF
                                                           : v1::EVALUATOR_SEPARATE);
    e.mutable_method()->set_generator_profile("gen");
    e.mutable_method()->set_evaluator_profile(m == "clgsce" ? "eval" : "gen");
    e.mutable_scoring()->set_preset("paper");
  }
  for (v1::EpisodeResult& r : f.results) {
    for (v1::IterationRecord& rec : *r.mutable_iterations()) {
      rec.set_generator_reply(absl::StrCat("```python\n# iteration ", rec.iteration(), "\n```"));
      rec.set_code(absl::StrCat("# iteration ", rec.iteration()));
      rec.set_observation(absl::StrCat("Action 1: fly north (iteration ", rec.iteration(), ")"));
      rec.set_generator_finish_reason("stop");
      rec.set_wall_s(0.25);
      if (!rec.evaluator_reply().empty()) {
        rec.set_verdict_yes(rec.success());
        if (!rec.success()) rec.set_feedback(absl::StrCat("fix action ", rec.iteration() + 1));
      }
    }
  }
  return f;
}

const v1::EpisodeResult* ResultOf(const Fixture& f, const std::string& id) {
  for (const auto& r : f.results) {
    if (r.episode_id() == id) return &r;
  }
  return nullptr;
}

// A run directory RUN_ROOT/golden whose journal holds the fixture's sweep "golden-1" with the
// results of the first `committed` episodes (all by default) committed and the sweep finished.
void WriteFixtureRun(const Fixture& f, const fs::path& run, size_t committed = ~size_t{0}) {
  fs::remove_all(run.parent_path());
  fs::create_directories(run);
  auto journal = coordinator::Journal::Open((run / "journal.db").string());
  ASSERT_TRUE(journal.ok()) << journal.status();
  ASSERT_TRUE((*journal)->CreateSweep("golden-1", f.spec, f.episodes, At(1000)).ok());
  auto leases = (*journal)->Lease("w", 1000, At(1001), absl::Seconds(600));
  ASSERT_TRUE(leases.ok());
  for (const auto& l : *leases) {
    size_t index = 0;
    while (f.episodes[index].episode_id() != l.episode.episode_id()) ++index;
    if (index >= committed) continue;
    auto outcome = (*journal)->Commit(l.lease_id, *ResultOf(f, l.episode.episode_id()), At(1002));
    ASSERT_TRUE(outcome.ok()) << outcome.status();
  }
  ASSERT_TRUE((*journal)->FinishIfComplete("golden-1", At(1003.5)).ok());
}

std::vector<Json> Lines(const std::string& text) {
  std::vector<Json> lines;
  for (absl::string_view line : absl::StrSplit(text, '\n', absl::SkipEmpty())) {
    lines.push_back(Json::parse(line));  // Throws (failing the test) on invalid JSON.
  }
  return lines;
}

Json Vec(const v1::Action& a) { return Json::array({a.dx(), a.dy(), a.dz(), a.dyaw()}); }

TEST(ExportJsonlTest, EveryEpisodeOnceWithTheJournalsFieldsAndAllIterations) {
  const Fixture f = ExportFixture();
  const fs::path run = TestDir("golden");
  WriteFixtureRun(f, run);
  const fs::path out = run / "episodes.jsonl";
  CommandRun r = Uavfarm(absl::StrCat("export ", run.string(), " --format jsonl --out ", out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr(absl::StrCat(f.episodes.size(), " episodes of sweep golden-1")));
  const std::vector<Json> lines = Lines(ReadFile(out));
  ASSERT_EQ(lines.size(), f.episodes.size());

  std::set<std::string> keys;
  for (size_t i = 0; i < lines.size(); ++i) {
    const Json& j = lines[i];
    const v1::EpisodeSpec& e = f.episodes[i];  // Plan order.
    SCOPED_TRACE(e.episode_id());
    EXPECT_EQ(j["schema"], "uavfarm.episode.v1");
    EXPECT_EQ(j["key"], coordinator::EpisodeKey(e, false));
    keys.insert(j["key"].get<std::string>());
    EXPECT_EQ(j["episode_id"], e.episode_id());
    EXPECT_EQ(j["sweep_id"], "golden-1");
    EXPECT_EQ(j["sweep_name"], "golden");
    EXPECT_EQ(j["method"], e.method().name());
    EXPECT_EQ(j["suite"], "demo/advanced");
    EXPECT_EQ(j["task"]["id"], e.task().id());
    EXPECT_EQ(j["task"]["text"], e.task().text());
    ASSERT_EQ(j["task"]["ground_truth"].size(), static_cast<size_t>(e.task().ground_truth_size()));
    EXPECT_EQ(j["task"]["ground_truth"][1], Vec(e.task().ground_truth(1)));
    EXPECT_EQ(j["repetition"], e.repetition() + 1);
    EXPECT_EQ(j["config"]["name"], e.evaluator_config().name());
    EXPECT_EQ(j["config"]["parts"].size(), static_cast<size_t>(e.evaluator_config().parts_size()));
    EXPECT_EQ(j["generator_profile"], "gen");
    EXPECT_EQ(j["seed"], absl::StrCat(e.seed()));  // A string: uint64 does not fit a double.

    const v1::EpisodeResult& res = *ResultOf(f, e.episode_id());
    EXPECT_EQ(j["status"], res.status() == v1::EPISODE_DONE ? "done" : "failed");
    EXPECT_EQ(j["failure"], res.failure_reason());
    ASSERT_EQ(j["caps"].size(), static_cast<size_t>(res.caps_size()));
    for (int c = 0; c < res.caps_size(); ++c) {
      EXPECT_EQ(j["caps"][c]["cap"], res.caps(c).cap());
      EXPECT_EQ(j["caps"][c]["final_iteration"], res.caps(c).final_iteration());
      EXPECT_EQ(j["caps"][c]["completeness"], res.caps(c).completeness());
      EXPECT_EQ(j["caps"][c]["success"], res.caps(c).success());
      EXPECT_EQ(j["caps"][c]["tokens"], res.caps(c).tokens());
      EXPECT_EQ(j["caps"][c]["cost_usd"], res.caps(c).cost_usd());
    }
    ASSERT_EQ(j["iterations"].size(), static_cast<size_t>(res.iterations_size()));
    for (int k = 0; k < res.iterations_size(); ++k) {
      const v1::IterationRecord& rec = res.iterations(k);
      const Json& it = j["iterations"][k];
      EXPECT_EQ(it["iteration"], rec.iteration());
      EXPECT_EQ(it["generator_reply"], rec.generator_reply());
      EXPECT_EQ(it["code"], rec.code());
      EXPECT_EQ(it["observation"], rec.observation());
      EXPECT_EQ(it["evaluator_reply"], rec.evaluator_reply());
      EXPECT_EQ(it["feedback"], rec.feedback());
      EXPECT_EQ(it["completeness"], rec.completeness());
      EXPECT_EQ(it["success"], rec.success());
      EXPECT_EQ(it["generator_usage"]["prompt_tokens"], rec.generator_usage().prompt_tokens());
      EXPECT_EQ(it["generator_usage"]["completion_tokens"],
                rec.generator_usage().completion_tokens());
      EXPECT_EQ(it["evaluator_usage"]["prompt_tokens"], rec.evaluator_usage().prompt_tokens());
      EXPECT_EQ(it["generator_model"], "m");
      EXPECT_EQ(it["generator_finish_reason"], "stop");
      EXPECT_EQ(it["latency_s"], rec.latency_s());
      EXPECT_EQ(it["cost_usd"], rec.cost_usd());
      EXPECT_EQ(it["wall_s"], rec.wall_s());
      ASSERT_EQ(it["flight"]["skill_calls"].size(), static_cast<size_t>(rec.trace().calls_size()));
      if (e.method().name() == "gsce") {
        EXPECT_TRUE(it["verdict"].is_null());  // Open loop: no evaluator, no verdict.
      } else {
        EXPECT_EQ(it["verdict"], rec.verdict_yes() ? "YES" : "NO");
      }
      // The action table agrees with the recorded completeness.
      int matched = 0, missed = 0;
      for (const Json& a : it["actions"]) {
        if (a["status"] == "matched") {
          ++matched;
          EXPECT_EQ(a["flown"].size(), 4u);
          EXPECT_EQ(a["expected"], Vec(e.task().ground_truth(a["matched_expected"].get<int>() - 1)));
        }
        if (a["status"] == "missed") {
          ++missed;
          EXPECT_TRUE(a["flown"].is_null());
        }
      }
      EXPECT_DOUBLE_EQ(static_cast<double>(matched) / e.task().ground_truth_size(),
                       rec.completeness());
      EXPECT_EQ(matched + missed, e.task().ground_truth_size());
    }
  }
  EXPECT_EQ(keys.size(), f.episodes.size());  // Every episode exactly once.
}

TEST(ExportJsonlTest, TheSameJournalGivesByteIdenticalOutputOnStdoutAndInAFile) {
  const Fixture f = ExportFixture();
  const fs::path run = TestDir("golden");
  WriteFixtureRun(f, run);
  const std::string cmd = absl::StrCat(UAVFARM_BIN_DIR, "/uavfarm export ", run.string(),
                                       " --format jsonl");
  CommandRun first = Shell(cmd + " --out " + (run / "a.jsonl").string() + " 2>/dev/null");
  CommandRun second = Shell(cmd + " --out " + (run / "b.jsonl").string() + " 2>/dev/null");
  CommandRun stdout_run = Shell(cmd + " 2>/dev/null");
  ASSERT_EQ(first.exit_code, 0);
  ASSERT_EQ(second.exit_code, 0);
  ASSERT_EQ(stdout_run.exit_code, 0);
  const std::string a = ReadFile(run / "a.jsonl");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, ReadFile(run / "b.jsonl"));
  EXPECT_EQ(a, stdout_run.output);
  EXPECT_FALSE(fs::exists(run / "a.jsonl.tmp"));  // Written through a rename.
}

TEST(ExportJsonlTest, EpisodesWithoutAResultAreExportedWithTheirStatusAndNoIterations) {
  const Fixture f = ExportFixture();
  const fs::path run = TestDir("golden");
  WriteFixtureRun(f, run, /*committed=*/10);
  CommandRun r = Uavfarm(absl::StrCat("export ", run.string(), " --format jsonl"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::vector<Json> lines = Lines(r.output);
  ASSERT_EQ(lines.size(), f.episodes.size());
  int without = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (i < 10) {
      EXPECT_EQ(lines[i]["status"], "done");
      continue;
    }
    ++without;
    EXPECT_EQ(lines[i]["status"], "running");  // Leased, never reported.
    EXPECT_TRUE(lines[i]["iterations"].empty());
    EXPECT_TRUE(lines[i]["caps"].empty());
    EXPECT_EQ(lines[i]["key"], coordinator::EpisodeKey(f.episodes[i], false));
  }
  EXPECT_EQ(without, static_cast<int>(f.episodes.size()) - 10);
}

// The journal's protobuf records refuse text that is not UTF-8, so this builds the sweep in
// memory: the export itself must never throw or write invalid JSON whatever a reply holds.
TEST(ExportJsonlTest, AReplyThatIsNotUtf8StillGivesValidJson) {
  const Fixture f = ExportFixture();
  coordinator::SweepEpisodes sweep;
  sweep.sweep.sweep_id = "golden-1";
  sweep.sweep.spec = f.spec;
  sweep.episodes = f.episodes;
  for (size_t i = 0; i < f.episodes.size(); ++i) {
    coordinator::EpisodeState state;
    state.episode_id = f.episodes[i].episode_id();
    state.status = f.results[i].status();
    sweep.states.push_back(state);
    sweep.result_index.push_back(static_cast<int>(i));
  }
  sweep.results = f.results;
  const std::string bad = std::string("print('caf") + '\xc3' + "') \xff\xfe end";
  sweep.results[0].mutable_iterations(0)->set_generator_reply(bad);
  sweep.results[0].mutable_iterations(0)->mutable_trace()->set_log("\x80\x81");
  sweep.results[0].mutable_iterations(0)->set_observation(std::string("\xed\xa0\x80"));  // A surrogate.

  const std::string jsonl = coordinator::RenderEpisodesJsonl(sweep);
  std::vector<Json> lines;
  ASSERT_NO_THROW(lines = Lines(jsonl));
  ASSERT_EQ(lines.size(), f.episodes.size());
  // U+FFFD stands where the bad bytes were; the rest of the reply is kept.
  const std::string reply = lines[0]["iterations"][0]["generator_reply"];
  EXPECT_THAT(reply, HasSubstr("print('caf\xef\xbf\xbd"));
  EXPECT_THAT(reply, HasSubstr("\xef\xbf\xbd end"));
  EXPECT_EQ(lines[1]["iterations"][0]["generator_reply"], f.results[1].iterations(0).generator_reply());

  const std::string log = coordinator::RenderInspectLog(sweep);
  Json parsed;
  ASSERT_NO_THROW(parsed = Json::parse(log));
  EXPECT_THAT(parsed["samples"][0]["messages"][2]["content"].get<std::string>(),
              HasSubstr("\xef\xbf\xbd end"));
}

TEST(ExportCommandTest, BadUsageAndUnknownRunsExitNonZeroWithAMessage) {
  const fs::path run = TestDir("golden");
  WriteFixtureRun(ExportFixture(), run);
  CommandRun no_format = Uavfarm(absl::StrCat("export ", run.string()));
  EXPECT_EQ(no_format.exit_code, 2);
  EXPECT_THAT(no_format.output, HasSubstr("--format must be jsonl or inspect"));
  CommandRun missing = Uavfarm("export /nonexistent/run --format jsonl");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.output, HasSubstr("/nonexistent/run"));
}

// ---- Inspect AI log -------------------------------------------------------------------------

const char kSchema[] = UAVFARM_SOURCE_DIR "/tests/unit/report/data/inspect_evallog_subset.schema.json";

// Validates the JSON file `doc` against the schema with python3-jsonschema (Draft 2020-12):
// "valid", or the first errors with their paths.
const char kValidate[] = R"(
import json, sys, jsonschema
schema = json.load(open(sys.argv[1]))
jsonschema.Draft202012Validator.check_schema(schema)
doc = json.load(open(sys.argv[2]))
errors = sorted(jsonschema.Draft202012Validator(schema).iter_errors(doc), key=lambda e: list(e.absolute_path))
for e in errors[:5]:
    print("/".join(str(p) for p in e.absolute_path), ":", e.message[:300])
print("valid" if not errors else "invalid")
sys.exit(1 if errors else 0)
)";

// Whether Debian's python3-jsonschema is there; the test fails (not skips) without it.
void RequireJsonschema() {
  CommandRun r = Shell("/usr/bin/python3 -c 'import jsonschema' 2>&1");
  ASSERT_EQ(r.exit_code, 0) << "python3-jsonschema is missing (" << r.output
                            << "): run scripts/setup-deps as root to install it";
}

CommandRun Validate(const fs::path& doc) {
  const fs::path script = TestDir("validate_json_schema.py");
  WriteFile(script, kValidate);
  return Shell(absl::StrCat("/usr/bin/python3 ", script.string(), " ", kSchema, " ", doc.string(),
                          " 2>&1"));
}

class ExportInspectTest : public ::testing::Test {
 protected:
  void SetUp() override {
    RequireJsonschema();
    f_ = ExportFixture();
    run_ = TestDir("golden");
    WriteFixtureRun(f_, run_);
    log_path_ = run_ / "golden.json";
    CommandRun r = Uavfarm(absl::StrCat("export ", run_.string(), " --format inspect --out ",
                                        log_path_.string()));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    log_ = Json::parse(ReadFile(log_path_));
  }

  const Json& Sample(const std::string& episode_id) const {
    for (const Json& s : log_["samples"]) {
      if (s["metadata"]["episode_id"] == episode_id) return s;
    }
    ADD_FAILURE() << "no sample for " << episode_id;
    return log_["samples"][0];
  }

  Fixture f_;
  fs::path run_, log_path_;
  Json log_;
};

TEST_F(ExportInspectTest, TheLogIsValidAgainstTheEvalLogSchemaSubset) {
  CommandRun v = Validate(log_path_);
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_THAT(v.output, HasSubstr("valid"));
}

TEST_F(ExportInspectTest, TheSchemaCheckRejectsDocumentsInspectWouldNotRead) {
  // Each a small break of the exported log that Inspect's reader refuses.
  std::vector<std::pair<std::string, Json>> broken;
  Json no_epoch = log_;
  no_epoch["samples"][0].erase("epoch");
  broken.emplace_back("a sample without its epoch", no_epoch);
  Json bad_status = log_;
  bad_status["status"] = "finished";
  broken.emplace_back("a status outside the enum", bad_status);
  Json extra = log_;
  extra["samples"][0]["scores"]["completeness"]["cap"] = 2;
  broken.emplace_back("a property the Score object does not have", extra);
  Json bad_role = log_;
  bad_role["samples"][0]["messages"][2]["role"] = "evaluator";
  broken.emplace_back("a message role Inspect does not know", bad_role);
  Json no_eval = log_;
  no_eval.erase("eval");
  broken.emplace_back("no eval spec", no_eval);
  for (const auto& [what, doc] : broken) {
    SCOPED_TRACE(what);
    const fs::path path = run_ / "broken.json";
    WriteFile(path, doc.dump());
    CommandRun v = Validate(path);
    EXPECT_EQ(v.exit_code, 1) << v.output;
    EXPECT_THAT(v.output, HasSubstr("invalid"));
  }
}

TEST_F(ExportInspectTest, OneSamplePerEpisodeKeyedByItsKeyAndRepetition) {
  EXPECT_EQ(log_["version"], 2);
  EXPECT_EQ(log_["status"], "success");
  EXPECT_EQ(log_["eval"]["task"], "golden");
  EXPECT_EQ(log_["eval"]["run_id"], "golden-1");
  // The journal's wall times, not the export's: 1000 s and 1003.5 s after the epoch.
  EXPECT_EQ(log_["eval"]["created"], "1970-01-01T00:16:40.000000+00:00");
  EXPECT_EQ(log_["stats"]["started_at"], "1970-01-01T00:16:40.000000+00:00");
  EXPECT_EQ(log_["stats"]["completed_at"], "1970-01-01T00:16:43.500000+00:00");
  ASSERT_EQ(log_["samples"].size(), f_.episodes.size());
  std::set<std::string> ids;
  for (size_t i = 0; i < f_.episodes.size(); ++i) {
    const Json& s = log_["samples"][i];
    const v1::EpisodeSpec& e = f_.episodes[i];
    EXPECT_EQ(s["id"], coordinator::EpisodeKey(e, false));
    EXPECT_EQ(s["epoch"], e.repetition() + 1);
    EXPECT_EQ(s["input"], e.task().text());
    EXPECT_THAT(s["target"].get<std::string>(), HasSubstr("[5.0, 0.0, 0.0, 0]\n[0.0, 5.0, 0.0, 90]"));
    ids.insert(s["id"].get<std::string>());
  }
  EXPECT_EQ(ids.size(), f_.episodes.size());
  EXPECT_EQ(log_["eval"]["dataset"]["samples"], f_.episodes.size());
}

TEST_F(ExportInspectTest, ScoresAreCompletenessAndSuccessAtTheHeadlineCap) {
  // clgsce, configuration 4, task 1, repetition 0: the fixture's result at cap 2.
  const std::string id = "golden-clgsce-c4-t1-r0";
  const v1::CapResult& at_cap = ResultOf(f_, id)->caps(2);
  ASSERT_EQ(at_cap.cap(), 2);
  const Json& s = Sample(id);
  EXPECT_EQ(s["scores"]["completeness"]["value"], at_cap.completeness());
  EXPECT_EQ(s["scores"]["success"]["value"], at_cap.success() ? "C" : "I");
  EXPECT_EQ(s["metadata"]["cap"], 2);
  EXPECT_EQ(s["metadata"]["iterations"], ResultOf(f_, id)->iterations_size());

  // The failed episode: an error, no scores, counted as unscored (the reports list it apart).
  const Json& failed = Sample("golden-self_refine-t3-r1");
  EXPECT_TRUE(failed["scores"].is_null());
  EXPECT_EQ(failed["error"]["message"], "gateway unavailable");

  double sum_completeness = 0, sum_success = 0;
  int n = 0;
  for (const v1::EpisodeResult& r : f_.results) {
    if (r.status() != v1::EPISODE_DONE) continue;
    sum_completeness += r.caps(2).completeness();
    sum_success += r.caps(2).success() ? 1 : 0;
    ++n;
  }
  const Json& scores = log_["results"]["scores"];
  ASSERT_EQ(scores.size(), 2u);
  EXPECT_EQ(scores[0]["name"], "completeness");
  EXPECT_EQ(scores[0]["scored_samples"], n);
  EXPECT_EQ(scores[0]["unscored_samples"], 1);
  EXPECT_NEAR(scores[0]["metrics"]["mean"]["value"].get<double>(), sum_completeness / n, 1e-12);
  EXPECT_EQ(scores[1]["name"], "success");
  EXPECT_NEAR(scores[1]["metrics"]["mean"]["value"].get<double>(), sum_success / n, 1e-12);
  EXPECT_GT(scores[1]["metrics"]["stderr"]["value"].get<double>(), 0);
  EXPECT_EQ(log_["results"]["completed_samples"], f_.results.size());
}

TEST_F(ExportInspectTest, MessagesAreTheGeneratorEvaluatorConversation) {
  // clgsce, configuration 2, task 2, repetition 0 runs three iterations; the first fails.
  const std::string id = "golden-clgsce-c2-t2-r0";
  const v1::EpisodeResult& r = *ResultOf(f_, id);
  ASSERT_EQ(r.iterations_size(), 3);
  const Json& messages = Sample(id)["messages"];
  std::vector<std::string> turns;
  for (const Json& m : messages) {
    std::string turn = m["role"];
    if (m["metadata"].is_object()) turn += "/" + m["metadata"]["role"].get<std::string>();
    turns.push_back(turn);
  }
  std::vector<std::string> expected = {"system", "user"};
  for (const v1::IterationRecord& rec : r.iterations()) {
    expected.push_back("assistant/generator");
    expected.push_back("user/observation");
    expected.push_back("assistant/evaluator");
    if (!rec.verdict_yes()) expected.push_back("user/feedback");
  }
  EXPECT_EQ(turns, expected);
  EXPECT_EQ(messages[1]["content"], Sample(id)["input"]);  // The task.
  EXPECT_EQ(messages[2]["content"], r.iterations(0).generator_reply());
  EXPECT_EQ(messages[3]["content"], r.iterations(0).observation());
  EXPECT_EQ(messages[4]["content"], r.iterations(0).evaluator_reply());
  EXPECT_EQ(messages[4]["metadata"]["verdict"], r.iterations(0).verdict_yes() ? "YES" : "NO");
  // The open-loop method has no evaluator turns.
  const Json& gsce = Sample("golden-gsce-t1-r0")["messages"];
  ASSERT_EQ(gsce.size(), 4u);
  EXPECT_EQ(gsce[2]["metadata"]["role"], "generator");
  EXPECT_EQ(gsce[3]["metadata"]["role"], "observation");
}

TEST_F(ExportInspectTest, TokensPerProfileAndTheExportIsDeterministic) {
  int64_t eval_input = 0;
  for (size_t i = 0; i < f_.results.size(); ++i) {
    if (f_.episodes[i].method().name() != "clgsce") continue;
    for (const v1::IterationRecord& rec : f_.results[i].iterations()) {
      eval_input += rec.evaluator_usage().prompt_tokens();
    }
  }
  EXPECT_EQ(log_["stats"]["model_usage"]["eval"]["input_tokens"], eval_input);
  EXPECT_TRUE(log_["stats"]["model_usage"].contains("gen"));
  const fs::path again = run_ / "again.json";
  CommandRun r = Uavfarm(absl::StrCat("export ", run_.string(), " --format inspect --out ",
                                      again.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(ReadFile(again), ReadFile(log_path_));
}

}  // namespace
}  // namespace uavfarm::report_test
