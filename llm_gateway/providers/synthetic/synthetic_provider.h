// SyntheticProvider: the gateway provider "synthetic" — a seeded error model of an LLM that
// writes drone code from a task's ground truth with realistic mistakes and judges observations
// with configured sensitivity and specificity (docs/synthetic-llm.md). Never evidence about an
// LLM: every reply's model name starts with "synthetic-", so reports can say so.
//
// A profile selects it with `provider: "synthetic"`; its `base_url` is empty (built-in
// defaults) or the path of a SyntheticConfig textproto merged over them ("file:" prefix
// allowed). Requests must carry CompleteRequest.task: role "generator" | "evaluator" |
// "self_evaluator", and the task inline (TaskRef.task) or by suite/task_id from the configured
// suites; an unknown task is FAILED_PRECONDITION naming it.
//
// Contract: the reply is a pure function of (config, sample key, messages, task, role) — no
// clock, no shared state — so Attempt() is thread-safe and a re-run gives the same text.
// Usage is counted from text length and latency is sampled (reported, and waited on the
// gateway clock only by latency.wall_time_scale).
#ifndef UAVFARM_LLM_GATEWAY_PROVIDERS_SYNTHETIC_SYNTHETIC_PROVIDER_H_
#define UAVFARM_LLM_GATEWAY_PROVIDERS_SYNTHETIC_SYNTHETIC_PROVIDER_H_

#include <map>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "llm_gateway/clock.h"
#include "llm_gateway/providers/provider.h"
#include "uavfarm/v1/gateway_config.pb.h"
#include "uavfarm/v1/llm.pb.h"
#include "uavfarm/v1/synthetic.pb.h"
#include "uavfarm/v1/task.pb.h"

namespace uavfarm::synthetic {

// One answer, before the gateway's accounting.
struct SyntheticAnswer {
  std::string content;
  std::string model;
  int64_t prompt_tokens = 0;
  int64_t completion_tokens = 0;  // Reasoning tokens included.
  int64_t reasoning_tokens = 0;
  double latency_s = 0;           // Sampled latency.
  std::string finish_reason;      // "length" when max_tokens cut the reply, else "stop".
};

class SyntheticProvider : public gateway::Provider {
 public:
  // Loads the config the profile names and the suites it lists.
  static absl::StatusOr<std::unique_ptr<SyntheticProvider>> Create(
      const v1::ModelProfile& profile, gateway::Clock* clock);
  // From a config already loaded (tests, tools); `model` as the profile would give it.
  static absl::StatusOr<std::unique_ptr<SyntheticProvider>> FromConfig(
      v1::SyntheticConfig config, const std::string& model, gateway::Clock* clock = nullptr);

  gateway::AttemptOutcome Attempt(const gateway::ProviderCall& call) override;
  bool ComputesLocally() const override { return true; }

  // The answer to `request`; errors are FAILED_PRECONDITION (unknown task) or
  // INVALID_ARGUMENT (missing role, bad conversation).
  absl::StatusOr<SyntheticAnswer> Answer(const v1::CompleteRequest& request,
                                         const v1::SamplingParams& params) const;

  const v1::SyntheticConfig& config() const { return config_; }
  const std::string& model() const { return model_; }

  // The task a request refers to (inline or from the configured suites).
  absl::StatusOr<v1::Task> ResolveTask(const v1::TaskRef& ref) const;

 private:
  SyntheticProvider(v1::SyntheticConfig config, std::map<std::string, v1::Suite> suites,
                    std::string model, gateway::Clock* clock);

  v1::SyntheticConfig config_;
  std::map<std::string, v1::Suite> suites_;  // By suite name.
  std::string model_;
  gateway::Clock* clock_;
};

// Registers the provider as "synthetic" (profiles with provider: "synthetic"; a base_url of
// file://PATH names a config, else the compiled-in defaults). Called by whatever assembles a
// gateway that serves such profiles (the gateway binary, the embedded farm, tests).
void RegisterSyntheticProvider(gateway::ProviderRegistry* registry);

// The model name reported for a profile: "synthetic-<model>" unless it already starts with
// "synthetic", "synthetic-<config name>" when the profile names no model.
std::string SyntheticModelName(const std::string& profile_model, const std::string& config_name);

}  // namespace uavfarm::synthetic

#endif  // UAVFARM_LLM_GATEWAY_PROVIDERS_SYNTHETIC_SYNTHETIC_PROVIDER_H_
