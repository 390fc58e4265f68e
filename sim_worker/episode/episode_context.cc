// EpisodeContext: the building blocks of a loop policy (loop_policy.h).
#include <algorithm>
#include <cstdio>
#include <map>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "base/hash.h"
#include "base/log.h"
#include "base/utf8.h"
#include "sim_worker/episode/flight.h"
#include "sim_worker/episode/loop_policy.h"
#include "sim_worker/episode/methods.h"
#include "sim_worker/episode/published_run.h"
#include "sim_worker/script/extract.h"

namespace uavfarm::episode {
namespace {

constexpr char kNoCodeObservation[] = "No code was found in the reply; nothing was flown.";

// A verbose log event of one step of an iteration, with the ids that find the episode.
void LogIteration(const v1::EpisodeSpec& spec, const v1::IterationRecord& record,
                  absl::string_view step, std::vector<base::LogField> fields) {
  if (!base::LogEnabled(base::LogLevel::kVerbose)) return;
  fields.insert(fields.begin(), {{"sweep", spec.sweep_id()},
                                 {"episode", spec.episode_id()},
                                 {"iteration", record.iteration()}});
  base::Log(base::LogLevel::kVerbose, "episode", absl::StrCat("iteration ", step),
            std::move(fields));
}

void LogExecuted(const v1::EpisodeSpec& spec, const v1::IterationRecord& record) {
  LogIteration(spec, record, "executed",
               {{"code", record.extraction_error().empty()},
                {"completeness", record.completeness()},
                {"success", record.success()},
                {"error", record.error()}});
}

std::string MessageHash(const v1::ChatMessage& m) {
  // FNV-1a 64 over role, NUL, content.
  return base::Fnv1a64Hasher().Update(m.role()).UpdateByte('\0').Update(m.content()).Hex();
}

v1::ChatMessage Message(const char* role, std::string content) {
  v1::ChatMessage m;
  m.set_role(role);
  m.set_content(std::move(content));
  return m;
}

// OpenAI's word, and that of the compatible servers (vLLM, llama.cpp, Ollama), for a reply
// that stopped at max_tokens (or whose reasoning used up the budget) rather than finishing.
bool CutOffAtTokenLimit(const std::string& finish_reason) { return finish_reason == "length"; }

absl::Status WithContext(const absl::Status& s, absl::string_view what) {
  return absl::Status(s.code(), absl::StrCat(what, ": ", s.message()));
}

}  // namespace

absl::StatusOr<std::unique_ptr<EpisodeContext>> EpisodeContext::Create(
    const v1::EpisodeSpec& spec, const LlmClient* llm, const std::atomic<bool>* cancelled,
    ContextOptions options) {
  std::unique_ptr<EpisodeContext> c(new EpisodeContext());
  c->spec_ = spec;
  c->llm_ = llm;
  c->cancelled_ = cancelled;
  c->options_ = options;
  if (spec.task().text().empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("episode ", spec.episode_id(), ": task ", spec.task().id(), " has no text"));
  }
  if (spec.iteration_cap() < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("episode ", spec.episode_id(), ": iteration_cap ", spec.iteration_cap(),
                     " is negative"));
  }
  absl::StatusOr<v1::MethodSpec> method = ResolveMethod(spec.method());
  if (!method.ok()) return WithContext(method.status(), absl::StrCat("method ", spec.method().name()));
  c->method_ = *std::move(method);
  const std::string where = absl::StrCat("method ", c->method_.name());
  if (c->method_.generator_profile().empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": no generator profile (set generator_profile in the method or "
                            "the sweep)"));
  }
  absl::StatusOr<PromptPack> pack = LoadPromptPack(c->method_.prompt_pack());
  if (!pack.ok()) return WithContext(pack.status(), where);
  c->pack_ = *std::move(pack);

  absl::StatusOr<scoring::Preset> preset = scoring::ResolveScoring(spec.scoring());
  if (!preset.ok()) return WithContext(preset.status(), "scoring");
  c->preset_ = *preset;
  absl::StatusOr<scoring::Matcher> matcher = scoring::ParseMatcher(spec.scoring().matcher());
  if (!matcher.ok()) return WithContext(matcher.status(), "scoring.matcher");
  c->matcher_ = *matcher;

  if (!c->method_.observation().empty()) {
    c->renderer_ = observe::FindRenderer(c->method_.observation());
    if (c->renderer_ == nullptr) {
      std::string known;
      for (const std::string& n : observe::RendererNames()) absl::StrAppend(&known, " ", n);
      return absl::InvalidArgumentError(absl::StrCat(
          where, ": unknown observation renderer '", c->method_.observation(), "' (known:", known,
          ")"));
    }
  }
  if (c->method_.evaluator() == v1::EVALUATOR_SEPARATE && c->method_.evaluator_profile().empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": no evaluator profile (set evaluator_profile in the method or "
                            "the sweep)"));
  }
  absl::StatusOr<EpisodePrompts> prompts =
      SelectEpisodePrompts(c->pack_, c->method_, spec.evaluator_config());
  if (!prompts.ok()) return WithContext(prompts.status(), where);
  c->evaluator_prompt_ = std::move(prompts->evaluator_prompt);
  c->correction_template_ = std::move(prompts->correction_template);
  c->self_eval_template_ = std::move(prompts->self_eval_template);
  c->prompt_sources_ = std::move(prompts->sources);
  return c;
}

void EpisodeContext::StartConversation() {
  conversation_ = pack_.generator_prefix;
  conversation_.push_back(
      Message("user", FillTemplate(pack_.task_message, {{"task", spec_.task().text()},
                                                        {"task_line", TaskLine(spec_.task())}})));
}

absl::StatusOr<v1::CompleteResponse> EpisodeContext::Call(
    const std::string& profile, const std::string& role,
    const std::vector<v1::ChatMessage>& messages, int iteration, const std::string& sample_tag,
    v1::IterationRecord* record) {
  v1::CompleteRequest request;
  request.set_profile(profile);
  for (const v1::ChatMessage& m : messages) {
    *request.add_messages() = m;
    record->add_prompt_hashes(MessageHash(m));
  }
  request.set_sweep_id(spec_.sweep_id());
  std::string key = absl::StrCat("seed=", spec_.seed(), "/rep=", spec_.repetition(),
                                 "/it=", iteration, "/", role);
  if (!sample_tag.empty()) absl::StrAppend(&key, "/", sample_tag);
  request.set_sample_key(key);
  request.mutable_task()->set_suite(spec_.suite());
  request.mutable_task()->set_task_id(spec_.task().id());
  request.mutable_task()->set_role(role);
  // Real providers ignore these; the synthetic one needs the task and what the evaluator sees.
  *request.mutable_task()->mutable_task() = spec_.task();
  if (role != "generator") {
    request.mutable_task()->set_observation(method_.observation());
    const auto& parts = spec_.evaluator_config().parts().empty()
                            ? method_.evaluator_parts()
                            : spec_.evaluator_config().parts();
    *request.mutable_task()->mutable_evaluator_parts() = parts;
  }
  absl::StatusOr<v1::CompleteResponse> response = llm_->Complete(request, *cancelled_);
  if (!response.ok()) {
    return WithContext(response.status(),
                       absl::StrCat(role, " call of iteration ", iteration, " (task ",
                                    spec_.task().id(), ")"));
  }
  record->set_latency_s(record->latency_s() + response->latency_s());
  record->set_cost_usd(record->cost_usd() + response->cost_usd());
  // A reply that is not UTF-8 could not go into the result (its strings must be UTF-8): it is
  // read with U+FFFD in place of each bad sequence, and the iteration's error says so.
  if (const int replaced = base::MakeValidUtf8(response->mutable_content()); replaced > 0) {
    record->set_error(absl::StrCat(record->error(), record->error().empty() ? "" : "; ", role,
                                   " reply was not valid UTF-8: ", replaced,
                                   " sequence(s) replaced with U+FFFD"));
  }
  return response;
}

absl::Status EpisodeContext::Generate(v1::IterationRecord* record, const std::string& sample_tag) {
  absl::StatusOr<v1::CompleteResponse> response =
      Call(method_.generator_profile(), "generator", conversation_, record->iteration(),
           sample_tag, record);
  if (!response.ok()) return response.status();
  record->set_generator_reply(response->content());
  *record->mutable_generator_usage() = response->usage();
  record->set_generator_model(response->model());
  record->set_generator_finish_reason(response->finish_reason());
  record->set_generator_truncated(CutOffAtTokenLimit(response->finish_reason()));
  conversation_.push_back(Message("assistant", response->content()));
  LogIteration(spec_, *record, "generated",
               {{"tokens", response->usage().completion_tokens()},
                {"finish_reason", response->finish_reason()}});
  return absl::OkStatus();
}

absl::Status EpisodeContext::FlyAndScore(v1::IterationRecord* record, bool observe,
                                         const std::string& sample_tag) {
  absl::StatusOr<script::ExtractedCode> code = script::ExtractCode(record->generator_reply());
  if (!code.ok()) {
    record->set_extraction_error(std::string(code.status().message()));
    if (observe) record->set_observation(kNoCodeObservation);
    // Nothing flew: an empty flight against the ground truth (complete only for an empty one).
    const scoring::MatchResult none = scoring::MatchActions(
        matcher_, {}, {spec_.task().ground_truth().begin(), spec_.task().ground_truth().end()},
        preset_);
    record->set_completeness(none.completeness);
    record->set_success(none.success);
    matches_.emplace_back(record->iteration(), none);
    LogExecuted(spec_, *record);
    return absl::OkStatus();
  }
  record->set_code(code->code);
  const std::string tag = sample_tag.empty() ? "" : absl::StrCat("/", sample_tag);
  absl::StatusOr<PublishedBehaviour> published = ResolvePublishedBehaviour(spec_.scoring());
  if (!published.ok()) return WithContext(published.status(), "scoring.published");
  if (published->Any()) return FlyAndScorePublished(*published, tag, observe, code->code, record);
  v1::SimSettings loop_settings = spec_.sim();
  loop_settings.set_seed(DeriveSeed(spec_.seed() ^ spec_.sim().seed(), absl::StrCat("loop", tag),
                                    record->iteration()));
  v1::SimSettings score_settings = spec_.sim();
  score_settings.set_seed(DeriveSeed(spec_.seed() ^ spec_.sim().seed(),
                                     absl::StrCat("score", tag), record->iteration()));
  const bool reuse = NoiseFree(spec_.sim());

  v1::Trace loop_trace;
  if (observe || reuse) {
    absl::StatusOr<v1::Trace> t = FlyScript(code->code, spec_.task(), loop_settings, spec_.limits());
    if (!t.ok()) return WithContext(t.status(), "simulator");
    loop_trace = *std::move(t);
  }
  v1::Trace score_trace;
  if (reuse) {
    score_trace = loop_trace;
  } else {
    absl::StatusOr<v1::Trace> t =
        FlyScript(code->code, spec_.task(), score_settings, spec_.limits());
    if (!t.ok()) return WithContext(t.status(), "simulator");
    score_trace = *std::move(t);
  }
  if (observe) {
    record->set_observation(observe::RenderTrace(*renderer_, loop_trace, spec_.task()));
  }
  FlightScore score = ScoreTrace(score_trace, spec_.task(), preset_, matcher_);
  record->set_completeness(score.match.completeness);
  record->set_success(score.match.success);
  for (v1::DetectedAction& a : score.actions) *record->add_scored_actions() = std::move(a);
  matches_.emplace_back(record->iteration(), score.match);
  // The record keeps the loop flight; an open-loop method has only the scoring flight.
  v1::Trace& kept = observe ? loop_trace : score_trace;
  if (!options_.keep_trace_samples) kept.clear_samples();
  *record->mutable_trace() = std::move(kept);
  LogExecuted(spec_, *record);
  return absl::OkStatus();
}

// The published pipeline's flights (published_run.h): its observation and its scorer's score.
absl::Status EpisodeContext::FlyAndScorePublished(const PublishedBehaviour& behaviour,
                                                  const std::string& tag, bool observe,
                                                  const std::string& code,
                                                  v1::IterationRecord* record) {
  absl::StatusOr<PublishedFormat> format =
      PublishedFormatFor(renderer_ != nullptr ? renderer_->name() : "");
  if (!format.ok()) return WithContext(format.status(), "scoring.published");
  // evaluate_task's task_name and method, as main.py names them.
  const std::map<std::string, std::string> kPublishedMethod = {
      {"gsce", "GSCE"}, {"self_refine", "self-refine"}, {"numerical", "numerical"},
      {"clgsce", "NL"}};
  auto published_method = kPublishedMethod.find(method_.name());
  const ScorerContext scorer{
      absl::StrContains(spec_.suite(), "basic") ? "basic" : "advanced",
      published_method != kPublishedMethod.end() ? published_method->second : method_.name()};
  v1::SimSettings settings = spec_.sim();
  v1::Trace kept;
  if (observe) {
    settings.set_seed(DeriveSeed(spec_.seed() ^ spec_.sim().seed(), absl::StrCat("loop", tag),
                                 record->iteration()));
    absl::StatusOr<PublishedFlight> flight = FlyPublished(
        code, spec_.task(), settings, spec_.limits(), behaviour, true, *format, preset_, scorer);
    if (!flight.ok()) return WithContext(flight.status(), "simulator");
    record->set_observation(flight->outcome.crashed ? flight->trace.error()
                                                    : flight->outcome.observation);
    kept = std::move(flight->trace);
  }
  settings.set_seed(DeriveSeed(spec_.seed() ^ spec_.sim().seed(), absl::StrCat("score", tag),
                               record->iteration()));
  absl::StatusOr<PublishedFlight> flight = FlyPublished(
      code, spec_.task(), settings, spec_.limits(), behaviour, false, *format, preset_, scorer);
  if (!flight.ok()) return WithContext(flight.status(), "simulator");
  const PublishedOutcome& outcome = flight->outcome;
  if (outcome.crashed) record->set_error(flight->trace.error());
  scoring::MatchResult match;
  match.correct = outcome.correct;
  match.expected = outcome.expected;
  match.completeness = outcome.completeness;
  match.success = outcome.success;
  record->set_completeness(outcome.completeness);
  record->set_success(outcome.success);
  matches_.emplace_back(record->iteration(), match);
  if (!observe) kept = std::move(flight->trace);
  if (!options_.keep_trace_samples) kept.clear_samples();
  *record->mutable_trace() = std::move(kept);
  LogExecuted(spec_, *record);
  return absl::OkStatus();
}

absl::StatusOr<Verdict> EpisodeContext::Evaluate(v1::IterationRecord* record) {
  if (method_.evaluator() == v1::EVALUATOR_NONE) {
    return absl::FailedPreconditionError(
        absl::StrCat("method ", method_.name(), " has no evaluator"));
  }
  absl::StatusOr<v1::CompleteResponse> response;
  if (method_.evaluator() == v1::EVALUATOR_SELF) {
    conversation_.push_back(Message(
        "user", FillTemplate(self_eval_template_, {{"observation", record->observation()},
                                                   {"evaluator_prompt", evaluator_prompt_},
                                                   {"task", spec_.task().text()},
                                                   {"task_line", TaskLine(spec_.task())}})));
    response = Call(method_.generator_profile(), "self_evaluator", conversation_,
                    record->iteration(), "", record);
    if (!response.ok()) return response.status();
    conversation_.push_back(Message("assistant", response->content()));
  } else {
    const std::vector<v1::ChatMessage> messages = {
        Message("system", evaluator_prompt_),
        Message("user", FillTemplate(pack_.evaluator_message,
                                     {{"task", spec_.task().text()},
                                      {"task_line", TaskLine(spec_.task())},
                                      {"observation", record->observation()}}))};
    response = Call(method_.evaluator_profile(), "evaluator", messages, record->iteration(), "",
                    record);
    if (!response.ok()) return response.status();
  }
  record->set_evaluator_reply(response->content());
  *record->mutable_evaluator_usage() = response->usage();
  record->set_evaluator_model(response->model());
  record->set_evaluator_finish_reason(response->finish_reason());
  record->set_evaluator_truncated(CutOffAtTokenLimit(response->finish_reason()));
  Verdict verdict = ParseVerdict(response->content(), method_.stop_rule());
  record->set_verdict_yes(verdict.yes);
  record->set_feedback(verdict.feedback);
  record->set_verdict_note(verdict.note);
  LogIteration(spec_, *record, "evaluated",
               {{"verdict", verdict.yes ? "YES" : "NO"}, {"note", verdict.note}});
  return verdict;
}

void EpisodeContext::AddCorrection(const Verdict& verdict, const v1::IterationRecord& record) {
  conversation_.push_back(Message(
      "user", FillTemplate(correction_template_, {{"feedback", verdict.feedback},
                                                  {"task", spec_.task().text()},
                                                  {"task_line", TaskLine(spec_.task())},
                                                  {"observation", record.observation()}})));
}

absl::StatusOr<std::vector<std::vector<v1::ChatMessage>>> EpisodeContext::RebuildPrompts(
    const v1::EpisodeResult& result) {
  std::vector<std::vector<v1::ChatMessage>> out;
  StartConversation();
  for (const v1::IterationRecord& record : result.iterations()) {
    std::vector<v1::ChatMessage> sent = conversation_;
    conversation_.push_back(Message("assistant", record.generator_reply()));
    if (method_.evaluator() == v1::EVALUATOR_SELF) {
      conversation_.push_back(Message(
          "user", FillTemplate(self_eval_template_, {{"observation", record.observation()},
                                                     {"evaluator_prompt", evaluator_prompt_},
                                                     {"task", spec_.task().text()},
                                                   {"task_line", TaskLine(spec_.task())}})));
      sent.insert(sent.end(), conversation_.begin(), conversation_.end());
      conversation_.push_back(Message("assistant", record.evaluator_reply()));
    } else if (method_.evaluator() == v1::EVALUATOR_SEPARATE) {
      sent.push_back(Message("system", evaluator_prompt_));
      sent.push_back(Message("user", FillTemplate(pack_.evaluator_message,
                                                  {{"task", spec_.task().text()},
                                                   {"task_line", TaskLine(spec_.task())},
                                                   {"observation", record.observation()}})));
    }
    std::vector<std::string> hashes;
    for (const v1::ChatMessage& m : sent) hashes.push_back(MessageHash(m));
    if (hashes.size() != static_cast<size_t>(record.prompt_hashes_size()) ||
        !std::equal(hashes.begin(), hashes.end(), record.prompt_hashes().begin())) {
      return absl::FailedPreconditionError(absl::StrCat(
          "iteration ", record.iteration(), ": the rebuilt messages do not match the ",
          record.prompt_hashes_size(), " recorded hashes (policy '", method_.policy(),
          "', or prompts that changed since the run)"));
    }
    out.push_back(std::move(sent));
    if (!record.verdict_yes()) {
      Verdict verdict;
      verdict.feedback = record.feedback();
      AddCorrection(verdict, record);
    }
  }
  return out;
}

const scoring::MatchResult* EpisodeContext::MatchOf(int iteration) const {
  for (const auto& [it, match] : matches_) {
    if (it == iteration) return &match;
  }
  return nullptr;
}

}  // namespace uavfarm::episode
