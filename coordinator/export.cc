#include "coordinator/export.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "coordinator/episode_actions.h"
#include "coordinator/episode_key.h"
#include "coordinator/episode_list.h"

namespace uavfarm::coordinator {
namespace {

using Json = nlohmann::ordered_json;

// Replaces bytes that are not UTF-8 with U+FFFD instead of throwing: replies are untrusted.
std::string Dump(const Json& j, int indent) {
  return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

Json Vector(const v1::Action& a) { return Json::array({a.dx(), a.dy(), a.dz(), a.dyaw()}); }
Json Vector(const v1::State& s) { return Json::array({s.x(), s.y(), s.z(), s.yaw()}); }

Json Usage(const v1::Usage& u) {
  return {{"prompt_tokens", u.prompt_tokens()},
          {"completion_tokens", u.completion_tokens()},
          {"reasoning_tokens", u.reasoning_tokens()}};
}

const char* ComplexityName(v1::Complexity c) {
  switch (c) {
    case v1::COMPLEXITY_LOW:
      return "low";
    case v1::COMPLEXITY_MEDIUM:
      return "medium";
    case v1::COMPLEXITY_HIGH:
      return "high";
    case v1::COMPLEXITY_VERY_HIGH:
      return "very_high";
    default:
      return nullptr;
  }
}

Json Complexity(v1::Complexity c) {
  const char* name = ComplexityName(c);
  return name == nullptr ? Json(nullptr) : Json(name);
}

const char* EvaluatorName(v1::EvaluatorKind kind) {
  switch (kind) {
    case v1::EVALUATOR_NONE:
      return "none";
    case v1::EVALUATOR_SELF:
      return "self";
    case v1::EVALUATOR_SEPARATE:
      return "separate";
    default:
      return "unspecified";
  }
}

bool Evaluated(const v1::EpisodeSpec& e) { return e.method().evaluator() != v1::EVALUATOR_NONE; }

Json Strings(const google::protobuf::RepeatedPtrField<std::string>& values) {
  Json out = Json::array();
  for (const std::string& v : values) out.push_back(v);
  return out;
}

// The iteration's flown actions against the ground truth, as `uavfarm show` tabulates them:
// each detected action in flight order (matched, mismatch, or extra past the ground truth under
// the positional rule), then each ground-truth transition nothing matched (missed). Null when
// the episode's scoring settings do not resolve.
Json Actions(const v1::EpisodeSpec& spec, const v1::IterationRecord& record) {
  absl::StatusOr<IterationMatch> m = MatchIteration(spec, record);
  if (!m.ok()) return nullptr;
  Json out = Json::array();
  const bool positional = m->matcher == scoring::Matcher::kPositional;
  for (size_t j = 0; j < m->detected.size(); ++j) {
    const DetectedAction& d = m->detected[j];
    // What the action was compared with: its match, else its positional counterpart.
    int compared = d.expected;
    if (compared < 0 && positional && j < m->expected.size()) compared = static_cast<int>(j);
    Json a;
    a["flown"] = Vector(d.transition);
    a["expected"] = compared >= 0 ? Vector(m->expected[compared]) : Json(nullptr);
    a["expected_index"] = compared >= 0 ? Json(compared + 1) : Json(nullptr);
    a["matched_expected"] = d.expected >= 0 ? Json(d.expected + 1) : Json(nullptr);
    a["status"] = d.expected >= 0 ? "matched" : d.extra ? "extra" : "mismatch";
    a["after"] = Vector(d.after);
    out.push_back(std::move(a));
  }
  for (size_t k = 0; k < m->expected.size(); ++k) {
    if (m->match.matched_detected_index[k] >= 0) continue;
    Json a;
    a["flown"] = nullptr;
    a["expected"] = Vector(m->expected[k]);
    a["expected_index"] = static_cast<int>(k) + 1;
    a["matched_expected"] = nullptr;
    a["status"] = "missed";
    a["after"] = nullptr;
    out.push_back(std::move(a));
  }
  return out;
}

Json Flight(const v1::Trace& t) {
  Json calls = Json::array();
  for (const v1::SkillCall& c : t.calls()) {
    calls.push_back({{"name", c.name()},
                     {"args", c.args()},
                     {"before", Vector(c.before())},
                     {"after", Vector(c.after())},
                     {"t_start", c.t_start()},
                     {"t_end", c.t_end()},
                     {"error", c.error()},
                     {"line", c.line()}});
  }
  return {{"skill_calls", std::move(calls)}, {"sim_time_s", t.sim_time_s()},
          {"collided", t.collided()},        {"error", t.error()},
          {"error_line", t.error_line()},    {"log", t.log()}};
}

Json Iteration(const v1::EpisodeSpec& spec, const v1::IterationRecord& r) {
  Json j;
  j["iteration"] = r.iteration();
  j["prompt_hashes"] = Strings(r.prompt_hashes());
  j["generator_reply"] = r.generator_reply();
  j["code"] = r.code();
  j["extraction_error"] = r.extraction_error();
  j["observation"] = r.observation();
  j["evaluator_reply"] = r.evaluator_reply();
  j["verdict"] = IterationWasJudged(spec, r) ? Json(r.verdict_yes() ? "YES" : "NO") : Json(nullptr);
  j["feedback"] = r.feedback();
  j["verdict_note"] = r.verdict_note();
  j["completeness"] = r.completeness();
  j["success"] = r.success();
  j["actions"] = Actions(spec, r);
  j["flight"] = Flight(r.trace());
  j["generator_usage"] = Usage(r.generator_usage());
  j["evaluator_usage"] = Usage(r.evaluator_usage());
  j["generator_model"] = r.generator_model();
  j["evaluator_model"] = r.evaluator_model();
  j["generator_finish_reason"] = r.generator_finish_reason();
  j["evaluator_finish_reason"] = r.evaluator_finish_reason();
  j["generator_truncated"] = r.generator_truncated();
  j["evaluator_truncated"] = r.evaluator_truncated();
  j["latency_s"] = r.latency_s();
  j["cost_usd"] = r.cost_usd();
  j["wall_s"] = r.wall_s();
  j["error"] = r.error();
  return j;
}

// ---- Inspect AI EvalLog -------------------------------------------------------------------
//
// Field names, required lists and enums follow Inspect's log schema
// (src/inspect_ai/_view/www/log-schema.json); its objects forbid other properties, so every
// object below carries exactly the properties that schema lists, nullable ones as null.

// "2026-12-17T08:28:29.250000+00:00": how Inspect writes times (Python's isoformat, UTC).
std::string IsoTime(absl::Time t) {
  if (t <= absl::UnixEpoch()) return "";
  const int64_t micros =
      static_cast<int64_t>(std::llround(absl::ToDoubleMicroseconds(t - absl::UnixEpoch())));
  return absl::FormatTime("%Y-%m-%dT%H:%M:%E6S+00:00", absl::FromUnixMicros(micros),
                          absl::UTCTimeZone());
}

Json GenerateConfig() {
  Json c;
  for (const char* field :
       {"max_retries", "timeout", "max_connections", "system_message", "max_tokens", "top_p",
        "temperature", "stop_seqs", "best_of", "frequency_penalty", "presence_penalty",
        "logit_bias", "seed", "top_k", "num_choices", "logprobs", "top_logprobs",
        "parallel_tool_calls", "internal_tools", "max_tool_output", "cache_prompt",
        "reasoning_effort", "reasoning_tokens", "reasoning_summary", "reasoning_history",
        "response_schema", "extra_body", "batch"}) {
    c[field] = nullptr;
  }
  return c;
}

Json EvalConfig(const v1::SweepSpec& spec) {
  Json c;
  for (const char* field :
       {"limit", "sample_id", "sample_shuffle", "epochs", "epochs_reducer", "approval",
        "fail_on_error", "continue_on_fail", "retry_on_error", "message_limit", "token_limit",
        "time_limit", "working_limit", "max_samples", "max_tasks", "max_subprocesses",
        "max_sandboxes", "sandbox_cleanup", "log_samples", "log_realtime", "log_images",
        "log_buffer", "log_shared", "score_display"}) {
    c[field] = nullptr;
  }
  if (spec.repetitions() > 0) c["epochs"] = spec.repetitions();
  c["log_samples"] = true;
  return c;
}

struct TokenCount {
  int64_t input = 0, output = 0, reasoning = 0;
  void Add(const v1::Usage& u) {
    input += u.prompt_tokens();
    output += u.completion_tokens();
    reasoning += u.reasoning_tokens();
  }
};

Json ModelUsage(const TokenCount& t) {
  return {{"input_tokens", t.input},
          {"output_tokens", t.output},
          {"total_tokens", t.input + t.output},
          {"input_tokens_cache_write", nullptr},
          {"input_tokens_cache_read", nullptr},
          {"reasoning_tokens", t.reasoning}};
}

// Tokens per gateway profile, in a fixed (name) order.
using UsageByProfile = std::map<std::string, TokenCount>;

void AddUsage(const v1::EpisodeSpec& e, const v1::EpisodeResult& r, UsageByProfile* usage) {
  for (const v1::IterationRecord& rec : r.iterations()) {
    (*usage)[e.method().generator_profile()].Add(rec.generator_usage());
    if (Evaluated(e)) (*usage)[e.method().evaluator_profile()].Add(rec.evaluator_usage());
  }
}

Json UsageJson(const UsageByProfile& usage) {
  Json out = Json::object();
  for (const auto& [profile, tokens] : usage) out[profile] = ModelUsage(tokens);
  return out;
}

// Inspect's stop reasons for a provider's finish_reason.
const char* StopReason(const std::string& finish_reason, bool truncated) {
  if (truncated || finish_reason == "length") return "max_tokens";
  if (finish_reason == "stop") return "stop";
  if (finish_reason == "tool_calls") return "tool_calls";
  if (finish_reason == "content_filter") return "content_filter";
  return "unknown";
}

Json SystemMessage(std::string id, std::string content) {
  return {{"id", std::move(id)}, {"content", std::move(content)}, {"source", nullptr},
          {"metadata", nullptr}, {"role", "system"}};
}

Json UserMessage(std::string id, std::string content, const char* source, Json metadata) {
  return {{"id", std::move(id)},
          {"content", std::move(content)},
          {"source", source == nullptr ? Json(nullptr) : Json(source)},
          {"metadata", std::move(metadata)},
          {"role", "user"},
          {"tool_call_id", nullptr}};
}

Json AssistantMessage(std::string id, std::string content, const std::string& model,
                      Json metadata) {
  return {{"id", std::move(id)},
          {"content", std::move(content)},
          {"source", "generate"},
          {"metadata", std::move(metadata)},
          {"role", "assistant"},
          {"tool_calls", nullptr},
          {"model", model.empty() ? Json(nullptr) : Json(model)}};
}

Json GeneratorMessage(const v1::EpisodeSpec& e, const v1::IterationRecord& r) {
  return AssistantMessage(
      absl::StrCat(e.episode_id(), "/", r.iteration(), "/generator"), r.generator_reply(),
      r.generator_model(),
      {{"role", "generator"},
       {"iteration", r.iteration()},
       {"profile", e.method().generator_profile()},
       {"finish_reason", r.generator_finish_reason()},
       {"truncated", r.generator_truncated()},
       {"extraction_error", r.extraction_error()},
       {"prompt_tokens", r.generator_usage().prompt_tokens()},
       {"completion_tokens", r.generator_usage().completion_tokens()},
       {"completeness", r.completeness()},
       {"success", r.success()}});
}

// The conversation as far as the journal keeps it: it stores each sent message's hash, not the
// (repeated) system prompt texts, so the system message names the hashes; then the task, and
// per iteration the generator's reply, the observation of its flight, the evaluator's reply and
// the feedback passed back to the generator.
Json Messages(const v1::EpisodeSpec& e, const v1::EpisodeResult* r) {
  Json messages = Json::array();
  std::string system = absl::StrCat(
      "uavfarm episode ", e.episode_id(), ": method ", e.method().name(), " (evaluator ",
      EvaluatorName(e.method().evaluator()), ", observation ", e.method().observation(),
      ", prompt pack ", e.method().prompt_pack(), "), evaluator configuration ",
      e.evaluator_config().name(),
      e.evaluator_config().parts().empty()
          ? ""
          : absl::StrCat(" (", absl::StrJoin(e.evaluator_config().parts(), ", "), ")"),
      ". The journal keeps a hash (FNV-1a 64) of every message sent, not the prompt texts; per "
      "iteration, generator's messages then evaluator's:");
  if (r != nullptr) {
    for (const v1::IterationRecord& rec : r->iterations()) {
      absl::StrAppend(&system, "\niteration ", rec.iteration(), ": ",
                      absl::StrJoin(rec.prompt_hashes(), " "));
    }
  }
  messages.push_back(SystemMessage(absl::StrCat(e.episode_id(), "/system"), system));
  messages.push_back(UserMessage(absl::StrCat(e.episode_id(), "/task"), e.task().text(), "input",
                                 nullptr));
  if (r == nullptr) return messages;
  for (const v1::IterationRecord& rec : r->iterations()) {
    const std::string id = absl::StrCat(e.episode_id(), "/", rec.iteration());
    messages.push_back(GeneratorMessage(e, rec));
    const v1::Trace& t = rec.trace();
    messages.push_back(UserMessage(
        id + "/observation", rec.observation(), nullptr,
        {{"role", "observation"},
         {"iteration", rec.iteration()},
         {"skill_calls", t.calls_size()},
         {"sim_time_s", t.sim_time_s()},
         {"collided", t.collided()},
         {"interpreter_error", t.error()},
         {"interpreter_error_line", t.error_line()}}));
    if (!Evaluated(e)) continue;
    messages.push_back(AssistantMessage(
        id + "/evaluator", rec.evaluator_reply(), rec.evaluator_model(),
        {{"role", "evaluator"},
         {"iteration", rec.iteration()},
         {"profile", e.method().evaluator_profile()},
         {"self_evaluation", e.method().evaluator() == v1::EVALUATOR_SELF},
         {"verdict", rec.verdict_yes() ? "YES" : "NO"},
         {"verdict_note", rec.verdict_note()},
         {"finish_reason", rec.evaluator_finish_reason()},
         {"truncated", rec.evaluator_truncated()},
         {"prompt_tokens", rec.evaluator_usage().prompt_tokens()},
         {"completion_tokens", rec.evaluator_usage().completion_tokens()}}));
    if (!rec.verdict_yes() && !rec.feedback().empty()) {
      messages.push_back(UserMessage(id + "/feedback", rec.feedback(), nullptr,
                                     {{"role", "feedback"}, {"iteration", rec.iteration()}}));
    }
  }
  return messages;
}

// The cap an episode is scored at in the log: the headline cap when the episode reports it,
// else its own largest (a sweep with independent caps runs the other caps as episodes of
// their own).
int ScoredCap(const v1::EpisodeSpec& e, int headline_cap) {
  int cap = -1;
  for (int c : e.report_caps()) {
    if (c == headline_cap) return c;
    cap = std::max(cap, c);
  }
  return cap >= 0 ? cap : e.iteration_cap();
}

const v1::CapResult* CapOf(const v1::EpisodeResult* r, int cap) {
  if (r == nullptr) return nullptr;
  for (const v1::CapResult& c : r->caps()) {
    if (c.cap() == cap) return &c;
  }
  return nullptr;
}

const v1::IterationRecord* RecordOf(const v1::EpisodeResult* r, int iteration) {
  if (r == nullptr) return nullptr;
  for (const v1::IterationRecord& rec : r->iterations()) {
    if (rec.iteration() == iteration) return &rec;
  }
  return nullptr;
}

Json Scores(const v1::CapResult& c) {
  const std::string explanation =
      absl::StrCat(c.correct(), " of ", c.expected(), " ground-truth transitions matched at cap ",
                   c.cap(), " (code of iteration ", c.final_iteration(), ")");
  const Json metadata = {{"cap", c.cap()},
                         {"final_iteration", c.final_iteration()},
                         {"correct", c.correct()},
                         {"expected", c.expected()}};
  return {{"completeness",
           {{"history", Json::array()},
            {"value", c.completeness()},
            {"answer", nullptr},
            {"explanation", explanation},
            {"metadata", metadata}}},
          {"success",
           {{"history", Json::array()},
            {"value", c.success() ? "C" : "I"},  // Inspect's CORRECT / INCORRECT.
            {"answer", nullptr},
            {"explanation", explanation},
            {"metadata", metadata}}}};
}

// What the sample's final answer is: the generator reply whose code is the result at the cap.
Json Output(const v1::EpisodeSpec& e, const v1::IterationRecord* final_record) {
  Json out = {{"model", e.method().generator_profile()},
              {"choices", Json::array()},
              {"completion", ""},
              {"usage", nullptr},
              {"time", nullptr},
              {"metadata", nullptr},
              {"error", nullptr}};
  if (final_record == nullptr) return out;
  const v1::IterationRecord& r = *final_record;
  if (!r.generator_model().empty()) out["model"] = r.generator_model();
  out["choices"].push_back(
      {{"message", GeneratorMessage(e, r)},
       {"stop_reason", StopReason(r.generator_finish_reason(), r.generator_truncated())},
       {"logprobs", nullptr}});
  out["completion"] = r.generator_reply();
  TokenCount t;
  t.Add(r.generator_usage());
  out["usage"] = ModelUsage(t);
  return out;
}

std::string TargetText(const v1::Task& task) {
  std::vector<std::string> lines;
  for (const v1::Action& a : task.ground_truth()) lines.push_back(ActionText(a));
  return absl::StrJoin(lines, "\n");
}

// Running sums for one score's mean and standard error (sample SD / sqrt(n), as Inspect's
// stderr metric).
struct Moments {
  int n = 0;
  double sum = 0, sum_sq = 0;
  void Add(double v) {
    ++n;
    sum += v;
    sum_sq += v * v;
  }
  double Mean() const { return n == 0 ? 0 : sum / n; }
  double Stderr() const {
    if (n < 2) return 0;
    const double var = std::max(0.0, (sum_sq - sum * sum / n) / (n - 1));
    return std::sqrt(var / n);
  }
};

Json Metric(const char* name, double value) {
  return {{"name", name}, {"value", value}, {"params", Json::object()}, {"metadata", nullptr}};
}

Json EvalScore(const char* name, const Moments& m, int unscored, int cap) {
  return {{"name", name},
          {"scorer", name},
          {"reducer", nullptr},
          {"scored_samples", m.n},
          {"unscored_samples", unscored},
          {"params", Json::object()},
          {"metrics", {{"mean", Metric("mean", m.Mean())}, {"stderr", Metric("stderr", m.Stderr())}}},
          {"metadata", {{"cap", cap}}}};
}

Json Scorer(const char* name) {
  return {{"name", name},
          {"options", nullptr},
          {"metrics", Json::array({{{"name", "mean"}, {"options", nullptr}},
                                   {{"name", "stderr"}, {"options", nullptr}}})},
          {"metadata", nullptr}};
}

Json ModelConfig(const std::string& profile) {
  return {{"model", profile}, {"config", GenerateConfig()}, {"base_url", nullptr},
          {"args", Json::object()}};
}

const char* LogStatus(v1::SweepState state) {
  switch (state) {
    case v1::SWEEP_DONE:
      return "success";
    case v1::SWEEP_CANCELLED:
      return "cancelled";
    default:
      return "started";
  }
}

}  // namespace

absl::StatusOr<SweepEpisodes> ReadSweepEpisodes(Journal& journal, const SweepRow& sweep) {
  SweepEpisodes out;
  out.sweep = sweep;
  absl::StatusOr<std::vector<v1::EpisodeSpec>> episodes = journal.Episodes(sweep.sweep_id);
  if (!episodes.ok()) return episodes.status();
  absl::StatusOr<std::vector<EpisodeState>> states = journal.EpisodeStates(sweep.sweep_id);
  if (!states.ok()) return states.status();
  absl::StatusOr<std::vector<v1::EpisodeResult>> results = journal.Results(sweep.sweep_id);
  if (!results.ok()) return results.status();
  if (states->size() != episodes->size()) {
    return absl::DataLossError(absl::StrCat("sweep ", sweep.sweep_id, " lists ",
                                            episodes->size(), " episodes but ", states->size(),
                                            " states"));
  }
  out.episodes = *std::move(episodes);
  out.states = *std::move(states);
  out.results = *std::move(results);
  std::map<std::string, int> index_of;
  for (size_t i = 0; i < out.results.size(); ++i) {
    index_of[out.results[i].episode_id()] = static_cast<int>(i);
  }
  for (const v1::EpisodeSpec& e : out.episodes) {
    auto it = index_of.find(e.episode_id());
    out.result_index.push_back(it == index_of.end() ? -1 : it->second);
  }
  return out;
}

nlohmann::ordered_json EpisodeJson(const SweepRow& sweep, const v1::EpisodeSpec& e,
                                   const EpisodeState& state, const v1::EpisodeResult* result) {
  Json ground_truth = Json::array();
  for (const v1::Action& a : e.task().ground_truth()) ground_truth.push_back(Vector(a));
  Json report_caps = Json::array();
  for (int c : e.report_caps()) report_caps.push_back(c);
  Json j;
  j["schema"] = kEpisodeSchema;
  j["key"] = EpisodeKey(e, sweep.spec.independent_caps());
  j["episode_id"] = e.episode_id();
  j["sweep_id"] = sweep.sweep_id;
  j["sweep_name"] = sweep.spec.name();
  // Whether a reply came from the synthetic provider (its model names all start so): such an
  // episode is a test of the farm, never evidence about a model.
  bool synthetic = false;
  if (result != nullptr) {
    for (const v1::IterationRecord& rec : result->iterations()) {
      synthetic |= absl::StartsWith(rec.generator_model(), "synthetic") ||
                   absl::StartsWith(rec.evaluator_model(), "synthetic");
    }
  }
  j["synthetic"] = synthetic;
  j["method"] = e.method().name();
  j["evaluator"] = EvaluatorName(e.method().evaluator());
  j["suite"] = e.suite();
  j["task"] = {{"id", e.task().id()},
               {"text", e.task().text()},
               {"complexity", Complexity(e.task().complexity())},
               {"ground_truth", std::move(ground_truth)}};
  j["repetition"] = e.repetition() + 1;
  j["config"] = {{"name", e.evaluator_config().name()},
                 {"parts", Strings(e.evaluator_config().parts())}};
  j["generator_profile"] = e.method().generator_profile();
  j["evaluator_profile"] = e.method().evaluator_profile();
  j["iteration_cap"] = e.iteration_cap();
  j["report_caps"] = std::move(report_caps);
  j["seed"] = absl::StrCat(e.seed());  // A uint64 does not fit a JSON reader's double.
  j["status"] = EpisodeStatusName(state.status);
  j["attempts"] = state.attempts;
  j["worker_id"] = result != nullptr ? result->worker_id() : state.worker_id;
  j["failure"] = result != nullptr && !result->failure_reason().empty() ? result->failure_reason()
                                                                         : state.failure;
  Json caps = Json::array();
  Json iterations = Json::array();
  if (result != nullptr) {
    for (const v1::CapResult& c : result->caps()) {
      caps.push_back({{"cap", c.cap()},
                      {"final_iteration", c.final_iteration()},
                      {"completeness", c.completeness()},
                      {"success", c.success()},
                      {"correct", c.correct()},
                      {"expected", c.expected()},
                      {"tokens", c.tokens()},
                      {"cost_usd", c.cost_usd()},
                      {"latency_s", c.latency_s()}});
    }
    for (const v1::IterationRecord& r : result->iterations()) iterations.push_back(Iteration(e, r));
  }
  j["caps"] = std::move(caps);
  j["iterations"] = std::move(iterations);
  return j;
}

std::string RenderEpisodesJsonl(const SweepEpisodes& s) {
  std::string out;
  for (size_t i = 0; i < s.episodes.size(); ++i) {
    absl::StrAppend(&out, Dump(EpisodeJson(s.sweep, s.episodes[i], s.states[i], s.ResultOf(i)), -1),
                    "\n");
  }
  return out;
}

namespace {

// What the Inspect log's header and results sum over its samples.
struct InspectTotals {
  Json sample_ids = Json::array();
  UsageByProfile usage;
  Moments completeness, success;
  int unscored = 0, completed = 0;
  bool synthetic = false;
  std::string generator_model;
  std::set<std::string> suites_seen;
  std::vector<std::string> suites;
  // Per method and configuration, for the results' metadata: the tables' cells in short.
  std::map<std::pair<std::string, std::string>, std::pair<Moments, Moments>> cells;
};

// The Inspect sample of episode `i`, added to `totals`.
Json InspectSample(const SweepEpisodes& s, size_t i, int headline_cap, bool independent,
                   InspectTotals* totals) {
  const v1::EpisodeSpec& e = s.episodes[i];
  const EpisodeState& state = s.states[i];
  const v1::EpisodeResult* r = s.ResultOf(i);
  if (totals->suites_seen.insert(e.suite()).second) totals->suites.push_back(e.suite());
  const std::string key = EpisodeKey(e, independent);
  totals->sample_ids.push_back(key);
  const int cap = ScoredCap(e, headline_cap);
  // A failed episode has no result at any cap: reports list it apart, Inspect as an error.
  const v1::CapResult* at_cap =
      r != nullptr && r->status() == v1::EPISODE_DONE ? CapOf(r, cap) : nullptr;
  const v1::IterationRecord* final_record =
      at_cap != nullptr ? RecordOf(r, at_cap->final_iteration())
      : r != nullptr && !r->iterations().empty() ? &r->iterations(r->iterations_size() - 1)
                                                 : nullptr;
  UsageByProfile usage;
  double wall_s = 0, latency_s = 0, cost_usd = 0;
  int64_t tokens = 0;
  if (r != nullptr) {
    ++totals->completed;
    AddUsage(e, *r, &usage);
    AddUsage(e, *r, &totals->usage);
    for (const v1::IterationRecord& rec : r->iterations()) {
      wall_s += rec.wall_s();
      latency_s += rec.latency_s();
      cost_usd += rec.cost_usd();
      tokens += rec.generator_usage().prompt_tokens() + rec.generator_usage().completion_tokens() +
                rec.evaluator_usage().prompt_tokens() + rec.evaluator_usage().completion_tokens();
      totals->synthetic |= absl::StartsWith(rec.generator_model(), "synthetic") ||
                   absl::StartsWith(rec.evaluator_model(), "synthetic");
      if (totals->generator_model.empty()) totals->generator_model = rec.generator_model();
    }
  }
  if (at_cap != nullptr && cap == headline_cap) {
    totals->completeness.Add(at_cap->completeness());
    totals->success.Add(at_cap->success() ? 1 : 0);
    auto& cell = totals->cells[{e.method().name(), e.evaluator_config().name()}];
    cell.first.Add(at_cap->completeness());
    cell.second.Add(at_cap->success() ? 1 : 0);
  } else {
    ++totals->unscored;
  }

  Json metadata = {{"key", key},
                   {"episode_id", e.episode_id()},
                   {"method", e.method().name()},
                   {"suite", e.suite()},
                   {"task", e.task().id()},
                   {"complexity", Complexity(e.task().complexity())},
                   {"config", e.evaluator_config().name()},
                   {"config_parts", Strings(e.evaluator_config().parts())},
                   {"repetition", e.repetition() + 1},
                   {"status", EpisodeStatusName(state.status)},
                   {"attempts", state.attempts},
                   {"cap", cap},
                   {"final_iteration", at_cap != nullptr ? Json(at_cap->final_iteration())
                                                         : Json(nullptr)},
                   {"iterations", r != nullptr ? r->iterations_size() : 0},
                   {"tokens", tokens},
                   {"cost_usd", cost_usd},
                   {"latency_s", latency_s},
                   {"generator_profile", e.method().generator_profile()},
                   {"evaluator_profile", e.method().evaluator_profile()},
                   {"seed", absl::StrCat(e.seed())}};
  Json error = nullptr;
  if (state.status == v1::EPISODE_FAILED) {
    const std::string failure =
        r != nullptr && !r->failure_reason().empty() ? r->failure_reason() : state.failure;
    error = {{"message", failure.empty() ? "failed on every attempt" : failure},
             {"traceback", ""},
             {"traceback_ansi", ""}};
  }
  return {{"id", key},
          {"epoch", e.repetition() + 1},
          {"input", e.task().text()},
          {"choices", nullptr},
          {"target", TargetText(e.task())},
          {"sandbox", nullptr},
          {"files", nullptr},
          {"setup", nullptr},
          {"messages", Messages(e, r)},
          {"output", Output(e, final_record)},
          {"scores", at_cap != nullptr ? Scores(*at_cap) : Json(nullptr)},
          {"metadata", std::move(metadata)},
          {"store", Json::object()},
          {"events", Json::array()},
          {"model_usage", UsageJson(usage)},
          {"total_time", r != nullptr ? Json(wall_s) : Json(nullptr)},
          {"working_time", nullptr},
          {"uuid", e.episode_id()},
          {"error", std::move(error)},
          {"error_retries", nullptr},
          {"attachments", Json::object()},
          {"limit", nullptr}};
}

}  // namespace

// Long for a reason: most of it is the log's header, field by field in the schema's order.
std::string RenderInspectLog(const SweepEpisodes& s) {
  const v1::SweepSpec& spec = s.sweep.spec;
  const int headline_cap = HeadlineCap(spec);
  const bool independent = spec.independent_caps();

  Json samples = Json::array();
  InspectTotals totals;
  for (size_t i = 0; i < s.episodes.size(); ++i) {
    samples.push_back(InspectSample(s, i, headline_cap, independent, &totals));
  }

  // The methods in the order the plan first runs them, as the solver steps.
  Json steps = Json::array();
  std::set<std::string> methods_seen;
  std::string generator_profile = spec.generator_profile(), evaluator_profile = spec.evaluator_profile();
  for (const v1::EpisodeSpec& e : s.episodes) {
    if (!methods_seen.insert(e.method().name()).second) continue;
    if (generator_profile.empty()) generator_profile = e.method().generator_profile();
    if (evaluator_profile.empty() && Evaluated(e)) evaluator_profile = e.method().evaluator_profile();
    steps.push_back({{"solver", e.method().name()},
                     {"params",
                      {{"evaluator", EvaluatorName(e.method().evaluator())},
                       {"observation", e.method().observation()},
                       {"prompt_pack", e.method().prompt_pack()},
                       {"evaluator_parts", Strings(e.method().evaluator_parts())},
                       {"generator_profile", e.method().generator_profile()},
                       {"evaluator_profile", e.method().evaluator_profile()},
                       {"policy", e.method().policy()}}}});
  }
  Json model_roles = Json::object();
  if (!generator_profile.empty()) model_roles["generator"] = ModelConfig(generator_profile);
  if (!evaluator_profile.empty()) model_roles["evaluator"] = ModelConfig(evaluator_profile);

  Json by_cell = Json::array();
  for (const auto& [cell, m] : totals.cells) {
    by_cell.push_back({{"method", cell.first},
                       {"config", cell.second},
                       {"samples", m.first.n},
                       {"completeness", m.first.Mean()},
                       {"success_rate", m.second.Mean()}});
  }
  Json tags = Json::array({"uavfarm"});
  if (totals.synthetic) tags.push_back("synthetic");
  const std::string created = IsoTime(s.sweep.submitted_at);

  Json eval = {
      {"eval_set_id", nullptr},
      {"eval_id", s.sweep.sweep_id},
      {"run_id", s.sweep.sweep_id},
      {"created", created},
      {"task", spec.name()},
      {"task_id", s.sweep.sweep_id},
      {"task_version", 0},
      {"task_file", nullptr},
      {"task_display_name", spec.name()},
      {"task_registry_name", nullptr},
      {"task_attribs", Json::object()},
      {"task_args", Json::object()},
      {"task_args_passed", Json::object()},
      {"solver", "uavfarm"},
      {"solver_args", nullptr},
      {"tags", std::move(tags)},
      {"dataset",
       {{"name", absl::StrJoin(totals.suites, ", ")},
        {"location", nullptr},
        {"samples", static_cast<int>(s.episodes.size())},
        {"sample_ids", std::move(totals.sample_ids)},
        {"shuffled", false}}},
      {"sandbox", nullptr},
      {"model", !totals.generator_model.empty() ? totals.generator_model
                : !generator_profile.empty() ? generator_profile
                                             : std::string("unknown")},
      {"model_generate_config", GenerateConfig()},
      {"model_base_url", nullptr},
      {"model_args", Json::object()},
      {"model_roles", std::move(model_roles)},
      {"config", EvalConfig(spec)},
      {"revision", nullptr},
      {"packages", Json::object()},
      {"metadata",
       {{"sweep_id", s.sweep.sweep_id},
        {"sweep_name", spec.name()},
        {"seed", absl::StrCat(spec.seed())},
        {"headline_cap", headline_cap},
        {"independent_caps", independent},
        {"synthetic", totals.synthetic},
        {"episode_schema", kEpisodeSchema}}},
      {"scorers", Json::array({Scorer("completeness"), Scorer("success")})},
      {"metrics", nullptr}};

  Json log = {
      {"version", 2},
      {"status", LogStatus(s.sweep.state)},
      {"eval", std::move(eval)},
      {"plan",
       {{"name", "plan"}, {"steps", std::move(steps)}, {"finish", nullptr},
        {"config", GenerateConfig()}}},
      {"results",
       {{"total_samples", static_cast<int>(s.episodes.size())},
        {"completed_samples", totals.completed},
        {"scores",
         Json::array(
             {EvalScore("completeness", totals.completeness, totals.unscored, headline_cap),
              EvalScore("success", totals.success, totals.unscored, headline_cap)})},
        {"metadata", {{"cap", headline_cap}, {"by_method", std::move(by_cell)}}}}},
      {"stats",
       {{"started_at", created},
        {"completed_at", IsoTime(s.sweep.finished_at)},
        {"model_usage", UsageJson(totals.usage)}}},
      {"error", nullptr},
      {"samples", std::move(samples)},
      {"reductions", nullptr}};
  return Dump(log, 2) + "\n";
}

}  // namespace uavfarm::coordinator
