#include "llm_gateway/providers/synthetic/synthetic_config.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "base/file.h"
#include "base/textproto.h"
#include "llm_gateway/providers/synthetic/flight_plan.h"
#include "llm_gateway/providers/synthetic/observation_parser.h"

namespace uavfarm::synthetic {

// Defined in the generated synthetic_defaults.cc (the textproto, embedded at build time).
extern const char kSyntheticDefaultsText[];

namespace {

absl::Status Probability(double p, const std::string& field) {
  if (!(p >= 0 && p <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("synthetic config: ", field, " = ", p, " is not a probability in [0, 1]"));
  }
  return absl::OkStatus();
}

absl::Status NonNegative(double v, const std::string& field) {
  if (!(v >= 0) || !std::isfinite(v)) {
    return absl::InvalidArgumentError(
        absl::StrCat("synthetic config: ", field, " = ", v, " must be finite and >= 0"));
  }
  return absl::OkStatus();
}

absl::Status Levels(const v1::LevelRates& r, const std::string& field) {
  for (auto [value, name] : {std::pair<double, const char*>{r.unlabelled(), "unlabelled"},
                             {r.low(), "low"},
                             {r.medium(), "medium"},
                             {r.high(), "high"},
                             {r.very_high(), "very_high"}}) {
    if (absl::Status s = Probability(value, absl::StrCat(field, ".", name)); !s.ok()) return s;
  }
  return absl::OkStatus();
}

std::string Resolve(const std::string& path, const std::string& base_dir) {
  if (path.empty() || path[0] == '/' || base_dir.empty()) return path;
  return absl::StrCat(base_dir, "/", path);
}

}  // namespace

absl::string_view DefaultConfigText() { return kSyntheticDefaultsText; }

absl::StatusOr<v1::SyntheticConfig> ParseSyntheticConfig(absl::string_view text,
                                                         const std::string& source,
                                                         const std::string& base_dir) {
  v1::SyntheticConfig config;
  if (absl::Status s =
          base::ParseTextProto(DefaultConfigText(), "built-in synthetic defaults", &config);
      !s.ok()) {
    return absl::InternalError(s.message());
  }
  if (!text.empty()) {
    v1::SyntheticConfig overrides;
    if (absl::Status s = base::ParseTextProto(text, source, &overrides); !s.ok()) return s;
    for (v1::SuiteRef& ref : *overrides.mutable_suites()) {
      if (ref.has_clgsce()) {
        ref.mutable_clgsce()->set_directory(Resolve(ref.clgsce().directory(), base_dir));
      } else if (!ref.native_path().empty()) {
        ref.set_native_path(Resolve(ref.native_path(), base_dir));
      }
    }
    // Merge the file's text over the defaults so fields it sets to 0 still override.
    v1::SyntheticConfig merged = config;
    if (absl::Status s = base::MergeTextProto(text, source, &merged); !s.ok()) return s;
    *merged.mutable_suites() = config.suites();
    merged.mutable_suites()->MergeFrom(overrides.suites());
    config = std::move(merged);
  }
  if (absl::Status s = ValidateSyntheticConfig(config); !s.ok()) {
    return absl::Status(s.code(), absl::StrCat(source, ": ", s.message()));
  }
  return config;
}

absl::StatusOr<v1::SyntheticConfig> DefaultSyntheticConfig() {
  return ParseSyntheticConfig("", "built-in synthetic defaults", "");
}

absl::StatusOr<v1::SyntheticConfig> LoadSyntheticConfig(const std::string& path) {
  absl::StatusOr<std::string> text = base::ReadFile(path);
  if (!text.ok()) {
    return absl::NotFoundError(absl::StrCat("synthetic config '", path, "' cannot be read"));
  }
  const size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return ParseSyntheticConfig(*text, path, dir);
}

absl::Status ValidateSyntheticConfig(const v1::SyntheticConfig& config) {
  const v1::SyntheticGeneratorParams& g = config.generator();
  for (const auto& [name, op] : g.operators()) {
    if (!OperatorFromName(name)) {
      return absl::InvalidArgumentError(
          absl::StrCat("synthetic config: generator.operators has unknown operator '", name,
                       "' (see docs/synthetic-llm.md for the names)"));
    }
    if (absl::Status s = Levels(op.rate(), absl::StrCat("generator.operators[", name, "].rate"));
        !s.ok()) {
      return s;
    }
    if (op.has_fix_multiplier()) {
      if (absl::Status s = NonNegative(op.fix_multiplier(),
                                       absl::StrCat("generator.operators[", name, "].fix_multiplier"));
          !s.ok()) {
        return s;
      }
    }
    if (op.has_regress_weight()) {
      if (absl::Status s = NonNegative(op.regress_weight(),
                                       absl::StrCat("generator.operators[", name, "].regress_weight"));
          !s.ok()) {
        return s;
      }
    }
  }
  if (g.has_rate_scale()) {
    if (absl::Status s = NonNegative(g.rate_scale(), "generator.rate_scale"); !s.ok()) return s;
  }
  for (auto [value, name] : {std::pair<double, const char*>{g.p_fix_named(), "p_fix_named"},
                             {g.p_fix_unnamed(), "p_fix_unnamed"},
                             {g.p_fix_other(), "p_fix_other"},
                             {g.p_regress(), "p_regress"},
                             {g.p_regress_late(), "p_regress_late"},
                             {g.p_regress_false_alarm(), "p_regress_false_alarm"},
                             {g.p_regenerate(), "p_regenerate"},
                             {g.p_absolute_yaw(), "p_absolute_yaw"}}) {
    if (absl::Status s = Probability(value, absl::StrCat("generator.", name)); !s.ok()) return s;
  }
  for (auto [value, name] :
       {std::pair<double, const char*>{g.style_relative_weight(), "style_relative_weight"},
        {g.style_waypoint_weight(), "style_waypoint_weight"},
        {g.style_helper_weight(), "style_helper_weight"}}) {
    if (absl::Status s = NonNegative(value, absl::StrCat("generator.", name)); !s.ok()) return s;
  }
  if (g.regress_onset() < 0) {
    return absl::InvalidArgumentError("synthetic config: generator.regress_onset must be >= 0");
  }
  const v1::SyntheticEvaluatorParams& e = config.evaluator();
  for (int i = 0; i < e.cells_size(); ++i) {
    const v1::EvaluatorCell& c = e.cells(i);
    const std::string where = absl::StrCat("evaluator.cells[", i, "]");
    if (c.observation() != "*" && !FormatFromName(c.observation())) {
      return absl::InvalidArgumentError(absl::StrCat(
          "synthetic config: ", where, ".observation '", c.observation(),
          "' is not one of semantic/published, semantic/paper, numerical, *"));
    }
    bool known_config = c.config() == "*";
    for (absl::string_view k : kEvaluatorConfigs) known_config |= c.config() == k;
    if (!known_config) {
      return absl::InvalidArgumentError(
          absl::StrCat("synthetic config: ", where, ".config '", c.config(),
                       "' is not one of roles, roles+rules, roles+references, all, *"));
    }
    for (auto [value, name] : {std::pair<double, const char*>{c.sensitivity(), "sensitivity"},
                               {c.specificity(), "specificity"},
                               {c.p_localize(), "p_localize"}}) {
      if (absl::Status s = Probability(value, absl::StrCat(where, ".", name)); !s.ok()) return s;
    }
  }
  if (e.cells_size() == 0) {
    return absl::InvalidArgumentError("synthetic config: evaluator.cells is empty");
  }
  for (auto [value, name] :
       {std::pair<double, const char*>{e.p_no_unparseable(), "p_no_unparseable"},
        {e.p_vague_unlocalized(), "p_vague_unlocalized"},
        {e.self_yes_bias(), "self_yes_bias"},
        {e.self_p_localize(), "self_p_localize"}}) {
    if (absl::Status s = Probability(value, absl::StrCat("evaluator.", name)); !s.ok()) return s;
  }
  for (auto [value, name] : {std::pair<double, const char*>{e.tolerance_m(), "tolerance_m"},
                             {e.tolerance_rel(), "tolerance_rel"},
                             {e.tolerance_deg(), "tolerance_deg"}}) {
    if (absl::Status s = NonNegative(value, absl::StrCat("evaluator.", name)); !s.ok()) return s;
  }
  if (!(config.usage().chars_per_token() > 0)) {
    return absl::InvalidArgumentError("synthetic config: usage.chars_per_token must be > 0");
  }
  if (config.usage().tokens_per_message() < 0 || config.usage().tokens_per_reply() < 0) {
    return absl::InvalidArgumentError("synthetic config: usage token overheads must be >= 0");
  }
  if (absl::Status s = NonNegative(config.usage().reasoning_ratio(), "usage.reasoning_ratio");
      !s.ok()) {
    return s;
  }
  const v1::SyntheticLatencyParams& l = config.latency();
  for (auto [value, name] : {std::pair<double, const char*>{l.base_s(), "base_s"},
                             {l.per_input_token_s(), "per_input_token_s"},
                             {l.per_output_token_s(), "per_output_token_s"},
                             {l.lognormal_sigma(), "lognormal_sigma"},
                             {l.wall_time_scale(), "wall_time_scale"}}) {
    if (absl::Status s = NonNegative(value, absl::StrCat("latency.", name)); !s.ok()) return s;
  }
  return Probability(l.p_transient_failure(), "latency.p_transient_failure");
}

double LevelRate(const v1::LevelRates& rates, v1::Complexity complexity) {
  switch (complexity) {
    case v1::COMPLEXITY_LOW:
      return rates.low();
    case v1::COMPLEXITY_MEDIUM:
      return rates.medium();
    case v1::COMPLEXITY_HIGH:
      return rates.high();
    case v1::COMPLEXITY_VERY_HIGH:
      return rates.very_high();
    default:
      return rates.unlabelled();
  }
}

const v1::EvaluatorCell* FindCell(const v1::SyntheticEvaluatorParams& params,
                                  absl::string_view observation, absl::string_view config) {
  for (int i = params.cells_size() - 1; i >= 0; --i) {
    const v1::EvaluatorCell& c = params.cells(i);
    const bool obs_ok = c.observation() == "*" || c.observation() == observation;
    const bool config_ok = c.config() == "*" || c.config() == config;
    if (obs_ok && config_ok) return &c;
  }
  return nullptr;
}

}  // namespace uavfarm::synthetic
