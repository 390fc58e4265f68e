#include "llm_gateway/providers/synthetic/synthetic_provider.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "datasets/suite_io.h"
#include "llm_gateway/providers/synthetic/seeded_random.h"
#include "llm_gateway/providers/synthetic/synthetic_config.h"
#include "llm_gateway/providers/synthetic/synthetic_evaluator.h"
#include "llm_gateway/providers/synthetic/synthetic_generator.h"

namespace uavfarm::synthetic {
namespace {

int64_t TextTokens(const std::string& text, double chars_per_token) {
  if (text.empty()) return 0;
  return static_cast<int64_t>(std::ceil(static_cast<double>(text.size()) / chars_per_token));
}

uint64_t RequestSeed(const v1::SyntheticConfig& config, const v1::CompleteRequest& request,
                     const v1::Task& task) {
  StableHash h;
  h.Add(absl::string_view("uavfarm-synthetic-v1")).Add(absl::string_view(config.name()));
  h.Add(absl::string_view(request.sample_key()));
  h.Add(static_cast<uint64_t>(request.messages_size()));
  for (const v1::ChatMessage& m : request.messages()) {
    h.Add(absl::string_view(m.role())).Add(absl::string_view(m.content()));
  }
  h.Add(absl::string_view(request.task().role()));
  h.Add(absl::string_view(request.task().suite())).Add(absl::string_view(task.id()));
  h.Add(absl::string_view(task.text()));
  for (const v1::Action& a : task.ground_truth()) {
    h.Add(a.dx()).Add(a.dy()).Add(a.dz()).Add(a.dyaw());
  }
  return h.value();
}

absl::StatusOr<std::string> AnswerEvaluation(const v1::SyntheticConfig& config,
                                     const v1::CompleteRequest& request, const v1::Task& task,
                                     bool self, uint64_t seed) {
  // The judged text is the last user message; the prompt configuration comes from TaskRef or
  // from the evaluator prompt (the system message, or for Self-Refine the same user message).
  const v1::ChatMessage* user = nullptr;
  const v1::ChatMessage* system = nullptr;
  for (const v1::ChatMessage& m : request.messages()) {
    if (m.role() == "user") user = &m;
    if (m.role() == "system" && system == nullptr) system = &m;
  }
  if (user == nullptr) {
    return absl::InvalidArgumentError(
        "synthetic evaluator: the request has no user message holding the observation");
  }
  EvaluatorCase c;
  c.task = &task;
  c.observation = std::string(ObservationPart(user->content()));
  c.self = self;
  if (!request.task().observation().empty()) {
    std::optional<ObservationFormat> f = FormatFromName(request.task().observation());
    if (!f) {
      return absl::InvalidArgumentError(absl::StrCat(
          "synthetic evaluator: unknown observation format '", request.task().observation(),
          "' (semantic/published, semantic/paper, numerical)"));
    }
    c.format = *f;
  }
  if (!request.task().evaluator_parts().empty()) {
    c.config = ConfigFromParts({request.task().evaluator_parts().begin(),
                                request.task().evaluator_parts().end()});
  } else if (self) {
    c.config = ConfigFromPrompt(user->content());
  } else if (system != nullptr) {
    c.config = ConfigFromPrompt(system->content());
  } else {
    c.config = "roles";
  }
  SeededRandom random(seed);
  return Evaluate(config.evaluator(), c, random).text;
}

}  // namespace

std::string SyntheticModelName(const std::string& profile_model, const std::string& config_name) {
  if (absl::StartsWith(profile_model, "synthetic")) return profile_model;
  if (profile_model.empty()) {
    return absl::StrCat("synthetic-", config_name.empty() ? "default" : config_name);
  }
  return absl::StrCat("synthetic-", profile_model);
}

SyntheticProvider::SyntheticProvider(v1::SyntheticConfig config,
                                     std::map<std::string, v1::Suite> suites, std::string model,
                                     gateway::Clock* clock)
    : config_(std::move(config)),
      suites_(std::move(suites)),
      model_(std::move(model)),
      clock_(clock) {}

absl::StatusOr<std::unique_ptr<SyntheticProvider>> SyntheticProvider::FromConfig(
    v1::SyntheticConfig config, const std::string& model, gateway::Clock* clock) {
  if (absl::Status s = ValidateSyntheticConfig(config); !s.ok()) return s;
  std::map<std::string, v1::Suite> suites;
  for (const v1::SuiteRef& ref : config.suites()) {
    absl::StatusOr<v1::Suite> suite = datasets::LoadSuite(ref);
    if (!suite.ok()) {
      return absl::Status(suite.status().code(),
                          absl::StrCat("synthetic provider: suite ", ref.ShortDebugString(),
                                       ": ", suite.status().message()));
    }
    suites[suite->name()] = *std::move(suite);
  }
  const std::string name = SyntheticModelName(model, config.name());
  return std::unique_ptr<SyntheticProvider>(
      new SyntheticProvider(std::move(config), std::move(suites), name, clock));
}

void RegisterSyntheticProvider(gateway::ProviderRegistry* registry) {
  registry->Register("synthetic", [](const v1::ModelProfile& profile,
                                     const gateway::ProviderContext& c)
                                      -> absl::StatusOr<std::unique_ptr<gateway::Provider>> {
    absl::StatusOr<std::unique_ptr<SyntheticProvider>> p =
        SyntheticProvider::Create(profile, c.clock);
    if (!p.ok()) return p.status();
    return std::unique_ptr<gateway::Provider>(std::move(*p));
  });
}

absl::StatusOr<std::unique_ptr<SyntheticProvider>> SyntheticProvider::Create(
    const v1::ModelProfile& profile, gateway::Clock* clock) {
  absl::string_view path = profile.base_url();
  absl::ConsumePrefix(&path, "file://") || absl::ConsumePrefix(&path, "file:");
  absl::StatusOr<v1::SyntheticConfig> config =
      path.empty() ? DefaultSyntheticConfig() : LoadSyntheticConfig(std::string(path));
  if (!config.ok()) {
    return absl::Status(config.status().code(), absl::StrCat("profile '", profile.name(), "': ",
                                                             config.status().message()));
  }
  return FromConfig(*std::move(config), profile.model(), clock);
}

absl::StatusOr<v1::Task> SyntheticProvider::ResolveTask(const v1::TaskRef& ref) const {
  if (ref.has_task()) {
    if (ref.task().ground_truth_size() == 0) {
      return absl::FailedPreconditionError(absl::StrCat(
          "synthetic provider: inline task '", ref.task().id(), "' has no ground truth"));
    }
    return ref.task();
  }
  if (ref.suite().empty() && ref.task_id().empty()) {
    return absl::FailedPreconditionError(
        "synthetic provider: the request names no task (CompleteRequest.task needs the task "
        "inline or a suite and task_id)");
  }
  auto suite = suites_.find(ref.suite());
  if (suite == suites_.end()) {
    std::vector<std::string> known;
    for (const auto& [name, s] : suites_) known.push_back(name);
    return absl::FailedPreconditionError(absl::StrCat(
        "synthetic provider: unknown suite '", ref.suite(), "' for task '", ref.task_id(),
        "'; configured suites: ", known.empty() ? "none" : absl::StrJoin(known, ", ")));
  }
  for (const v1::Task& task : suite->second.tasks()) {
    if (task.id() == ref.task_id()) return task;
  }
  return absl::FailedPreconditionError(absl::StrCat("synthetic provider: suite '", ref.suite(),
                                                    "' has no task '", ref.task_id(), "'"));
}

absl::StatusOr<SyntheticAnswer> SyntheticProvider::Answer(const v1::CompleteRequest& request,
                                                          const v1::SamplingParams& params) const {
  const std::string& role = request.task().role();
  if (role != "generator" && role != "evaluator" && role != "self_evaluator") {
    return absl::InvalidArgumentError(absl::StrCat(
        "synthetic provider: CompleteRequest.task.role is '", role,
        "'; it must be generator, evaluator or self_evaluator"));
  }
  absl::StatusOr<v1::Task> task = ResolveTask(request.task());
  if (!task.ok()) return task.status();
  const uint64_t seed = RequestSeed(config_, request, *task);

  SyntheticAnswer answer;
  answer.model = model_;
  if (role == "generator") {
    std::vector<v1::ChatMessage> messages(request.messages().begin(), request.messages().end());
    absl::StatusOr<Generation> g = Generate(config_.generator(), *task, messages, seed);
    if (!g.ok()) return g.status();
    answer.content = std::move(g->reply);
  } else {
    absl::StatusOr<std::string> text =
        AnswerEvaluation(config_, request, *task, role == "self_evaluator", seed);
    if (!text.ok()) return text.status();
    answer.content = *std::move(text);
  }

  const v1::SyntheticUsageParams& usage = config_.usage();
  int64_t visible = TextTokens(answer.content, usage.chars_per_token());
  answer.finish_reason = "stop";
  if (params.has_max_tokens() && params.max_tokens() > 0 && visible > params.max_tokens()) {
    // A real model stops at the cap mid-text, and says so.
    answer.content.resize(static_cast<size_t>(params.max_tokens() * usage.chars_per_token()));
    visible = params.max_tokens();
    answer.finish_reason = "length";
  }
  for (const v1::ChatMessage& m : request.messages()) {
    answer.prompt_tokens += TextTokens(m.content(), usage.chars_per_token()) +
                            usage.tokens_per_message();
  }
  answer.prompt_tokens += usage.tokens_per_reply();
  answer.reasoning_tokens =
      static_cast<int64_t>(std::llround(static_cast<double>(visible) * usage.reasoning_ratio()));
  answer.completion_tokens = visible + answer.reasoning_tokens;

  const v1::SyntheticLatencyParams& l = config_.latency();
  SeededRandom latency_random(StableHash().Add(seed).Add(absl::string_view("latency")).value());
  const double median = l.base_s() + l.per_input_token_s() * answer.prompt_tokens +
                        l.per_output_token_s() * answer.completion_tokens;
  answer.latency_s = median * std::exp(l.lognormal_sigma() * latency_random.StandardNormal());
  return answer;
}

gateway::AttemptOutcome SyntheticProvider::Attempt(const gateway::ProviderCall& call) {
  gateway::AttemptOutcome outcome;
  const double p_fail = config_.latency().p_transient_failure();
  if (p_fail > 0) {
    SeededRandom r(StableHash()
                       .Add(absl::string_view(call.cache_key))
                       .Add(static_cast<uint64_t>(call.attempt))
                       .value());
    if (r.Bernoulli(p_fail)) {
      outcome.status = absl::UnavailableError(absl::StrCat(
          "synthetic provider: injected transient failure (latency.p_transient_failure = ",
          p_fail, ")"));
      outcome.failure = gateway::FailureKind::kServerError;
      outcome.http_status = 503;
      return outcome;
    }
  }
  absl::StatusOr<SyntheticAnswer> answer = Answer(call.request, call.params);
  if (!answer.ok()) {
    outcome.status = answer.status();
    outcome.failure = gateway::FailureKind::kFatal;
    return outcome;
  }
  const double wait = answer->latency_s * config_.latency().wall_time_scale();
  if (wait > 0 && clock_ != nullptr) clock_->SleepFor(absl::Seconds(wait));
  outcome.http_status = 200;
  outcome.reply.content = std::move(answer->content);
  outcome.reply.model = answer->model;
  outcome.reply.prompt_tokens = answer->prompt_tokens;
  outcome.reply.completion_tokens = answer->completion_tokens;
  outcome.reply.reasoning_tokens = answer->reasoning_tokens;
  outcome.reply.latency_s = answer->latency_s;
  outcome.reply.finish_reason = std::move(answer->finish_reason);
  return outcome;
}

}  // namespace uavfarm::synthetic
