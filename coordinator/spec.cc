#include "coordinator/spec.h"

#include <algorithm>
#include <filesystem>
#include <set>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "base/file.h"
#include "base/textproto.h"
#include "coordinator/planner.h"
#include "datasets/suite_io.h"
#include "scoring/match.h"
#include "sim_worker/episode/methods.h"
#include "sim_worker/episode/published_behaviour.h"

namespace uavfarm::coordinator {
namespace {

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// Collects problems with their field paths.
class Problems {
 public:
  void Add(const std::string& path, absl::string_view what) {
    lines_.push_back(absl::StrCat(path, ": ", what));
  }
  void AddRaw(std::string line) { lines_.push_back(std::move(line)); }
  bool empty() const { return lines_.empty(); }
  absl::Status ToStatus() const {
    return absl::InvalidArgumentError(absl::StrJoin(lines_, "\n"));
  }

 private:
  std::vector<std::string> lines_;
};

void CheckNames(const std::string& path, const google::protobuf::RepeatedPtrField<std::string>& names,
                const std::vector<std::string>& known, absl::string_view what,
                Problems* problems) {
  for (int i = 0; i < names.size(); ++i) {
    if (!Contains(known, names[i])) {
      problems->Add(absl::StrCat(path, "[", i, "]"),
                    absl::StrCat("unknown ", what, " '", names[i], "' (the sweep has: ",
                                 absl::StrJoin(known, ", "), ")"));
    }
  }
}

void CheckCaps(const std::string& path, const google::protobuf::RepeatedField<int32_t>& caps,
               Problems* problems) {
  for (int i = 0; i < caps.size(); ++i) {
    if (caps[i] < 0) problems->Add(absl::StrCat(path, "[", i, "]"),
                                   absl::StrCat(caps[i], " is negative"));
    if (caps[i] > 100) problems->Add(absl::StrCat(path, "[", i, "]"),
                                     absl::StrCat(caps[i], " is above the limit of 100"));
  }
}

// Loads the spec's suites into `suites`; returns their names, the ones grids may use.
std::vector<std::string> LoadSuites(const v1::SweepSpec& spec, std::vector<v1::Suite>* suites,
                                    Problems* problems) {
  std::vector<std::string> suite_names;
  if (spec.suites().empty()) problems->Add("suites", "at least one suite is needed");
  for (int i = 0; i < spec.suites_size(); ++i) {
    absl::StatusOr<v1::Suite> suite = datasets::LoadSuite(spec.suites(i));
    if (!suite.ok()) {
      problems->Add(absl::StrCat("suites[", i, "]"), suite.status().message());
      continue;
    }
    if (Contains(suite_names, suite->name())) {
      problems->Add(absl::StrCat("suites[", i, "]"),
                    absl::StrCat("suite '", suite->name(), "' is listed twice"));
      continue;
    }
    suite_names.push_back(suite->name());
    suites->push_back(*std::move(suite));
  }
  return suite_names;
}

// Checks a resolved method, at `path`, against what the farm knows and the sweep gives it.
void CheckMethod(const v1::MethodSpec& m, const std::string& path, const v1::SweepSpec& spec,
                 const SpecContext& context, Problems* problems) {
  if (!m.observation().empty() && !context.observation_formats.empty() &&
      !Contains(context.observation_formats, m.observation())) {
    problems->Add(absl::StrCat(path, ".observation"),
                  absl::StrCat("unknown observation format '", m.observation(), "' (known: ",
                               absl::StrJoin(context.observation_formats, ", "), ")"));
  }
  if (!context.policies.empty() && !Contains(context.policies, m.policy())) {
    std::vector<std::string> known;
    for (const std::string& p : context.policies) known.push_back(p.empty() ? "\"\" (standard)" : p);
    problems->Add(absl::StrCat(path, ".policy"),
                  absl::StrCat("unknown loop policy '", m.policy(), "' (known: ",
                               absl::StrJoin(known, ", "), ")"));
  }
  for (const std::string* profile : {&m.generator_profile(), &m.evaluator_profile()}) {
    if (!profile->empty() && !context.profiles.empty() &&
        !Contains(context.profiles, *profile)) {
      problems->Add(path, absl::StrCat("model profile '", *profile,
                                       "' is not known to the gateway"));
    }
  }
  // Every LLM role needs a model profile, from the method or the sweep.
  if (m.generator_profile().empty() && spec.generator_profile().empty()) {
    problems->Add(path, "no model profile for the generator: set generator_profile in the "
                        "method or the sweep (`uavfarm submit --profile NAME` sets both)");
  }
  if (m.evaluator() == v1::EVALUATOR_SEPARATE && m.evaluator_profile().empty() &&
      spec.evaluator_profile().empty()) {
    problems->Add(path, "no model profile for the evaluator: set evaluator_profile in the "
                        "method or the sweep");
  }
  if (m.has_scoring()) {
    // The episodes run with the merged settings, so those are what must hold.
    const v1::ScoringSpec merged = ScoringFor(spec.scoring(), m);
    if (absl::StatusOr<scoring::Preset> p = scoring::ResolveScoring(merged); !p.ok()) {
      problems->Add(path + ".scoring", p.status().message());
    }
    // Checked here, not in the worker: there every episode of the method would fail.
    absl::StatusOr<episode::PublishedBehaviour> b = episode::ResolvePublishedBehaviour(merged);
    if (b.ok() && b->Any()) {
      if (absl::StatusOr<episode::PublishedFormat> f =
              episode::PublishedFormatFor(m.observation());
          !f.ok()) {
        problems->Add(path + ".scoring", f.status().message());
      }
    }
  }
}

// Resolves and checks the spec's methods into `methods`; returns their names.
std::vector<std::string> LoadMethods(const v1::SweepSpec& spec, const SpecContext& context,
                                     std::vector<v1::MethodSpec>* methods, Problems* problems) {
  std::vector<std::string> method_names;
  if (spec.methods().empty()) problems->Add("methods", "at least one method is needed");
  for (int i = 0; i < spec.methods_size(); ++i) {
    const std::string path = absl::StrCat("methods[", i, "]");
    absl::StatusOr<v1::MethodSpec> m = episode::ResolveMethod(spec.methods(i));
    if (!m.ok()) {
      // ResolveMethod's messages start with the field name ("name: ...").
      problems->AddRaw(absl::StrCat(path, ".", m.status().message()));
      continue;
    }
    if (Contains(method_names, m->name())) {
      problems->Add(absl::StrCat(path, ".name"), absl::StrCat("method '", m->name(), "' twice"));
      continue;
    }
    CheckMethod(*m, path, spec, context, problems);
    method_names.push_back(m->name());
    methods->push_back(*std::move(m));
  }
  return method_names;
}

// Checks the spec's evaluator configurations into `configs`; returns their names.
std::vector<std::string> LoadEvaluatorConfigs(const v1::SweepSpec& spec,
                                              std::vector<v1::EvaluatorConfig>* configs,
                                              Problems* problems) {
  std::vector<std::string> config_names;
  for (int i = 0; i < spec.evaluator_configs_size(); ++i) {
    const v1::EvaluatorConfig& c = spec.evaluator_configs(i);
    const std::string path = absl::StrCat("evaluator_configs[", i, "]");
    if (c.name().empty()) problems->Add(path + ".name", "must not be empty");
    if (Contains(config_names, c.name())) problems->Add(path + ".name", "given twice");
    if (absl::Status s = episode::ValidateEvaluatorConfig(c); !s.ok()) {
      problems->Add(path + ".parts", s.message());
    }
    config_names.push_back(c.name());
    configs->push_back(c);
  }
  return config_names;
}

// The sweep's own settings: repetitions, caps, profiles, scoring, headline cap and limits.
void CheckSweepSettings(const v1::SweepSpec& spec, const SpecContext& context,
                        Problems* problems) {
  if (spec.repetitions() < 1) {
    problems->Add("repetitions", absl::StrCat(spec.repetitions(), " is not ≥ 1"));
  }
  CheckCaps("iteration_caps", spec.iteration_caps(), problems);
  if (spec.iteration_caps().empty() && spec.grids().empty()) {
    problems->Add("iteration_caps", "empty grid: give at least one cap (0 = open loop)");
  }
  if (!context.profiles.empty()) {
    for (const auto& [path, profile] :
         {std::pair<const char*, const std::string*>{"generator_profile", &spec.generator_profile()},
          {"evaluator_profile", &spec.evaluator_profile()}}) {
      if (!profile->empty() && !Contains(context.profiles, *profile)) {
        problems->Add(path, absl::StrCat("model profile '", *profile,
                                         "' is not known to the gateway (known: ",
                                         absl::StrJoin(context.profiles, ", "), ")"));
      }
    }
  }
  if (absl::StatusOr<scoring::Preset> p = scoring::ResolveScoring(spec.scoring()); !p.ok()) {
    problems->Add("scoring", p.status().message());
  }
  if (!spec.scoring().matcher().empty()) {
    if (auto m = scoring::ParseMatcher(spec.scoring().matcher()); !m.ok()) {
      problems->Add("scoring.matcher", m.status().message());
    }
  }
  if (spec.headline_cap() != 0) {
    // The headline tables report this cap; a cap no grid runs would leave them empty.
    std::set<int> caps(spec.iteration_caps().begin(), spec.iteration_caps().end());
    for (const v1::Grid& grid : spec.grids()) {
      caps.insert(grid.iteration_caps().begin(), grid.iteration_caps().end());
    }
    if (caps.count(spec.headline_cap()) == 0) {
      problems->Add("headline_cap",
                    absl::StrCat(spec.headline_cap(), " is not one of the sweep's iteration caps (",
                                 absl::StrJoin(caps, ", "), "); 0 = the largest"));
    }
  }
  if (spec.budget_usd() < 0) problems->Add("budget_usd", "must not be negative");
  if (spec.max_attempts() < 0) problems->Add("max_attempts", "must not be negative");
}

// Each grid names only suites, methods and configurations the sweep defines.
void CheckGrids(const v1::SweepSpec& spec, const std::vector<std::string>& suite_names,
                const std::vector<std::string>& method_names,
                const std::vector<std::string>& config_names, Problems* problems) {
  for (int g = 0; g < spec.grids_size(); ++g) {
    const v1::Grid& grid = spec.grids(g);
    const std::string path = absl::StrCat("grids[", g, "]");
    CheckNames(path + ".suites", grid.suites(), suite_names, "suite", problems);
    CheckNames(path + ".methods", grid.methods(), method_names, "method", problems);
    CheckNames(path + ".evaluator_configs", grid.evaluator_configs(), config_names,
               "evaluator configuration", problems);
    if (grid.repetitions() < 0) problems->Add(path + ".repetitions", "must not be negative");
    CheckCaps(path + ".iteration_caps", grid.iteration_caps(), problems);
    if (grid.iteration_caps().empty() && spec.iteration_caps().empty()) {
      problems->Add(path + ".iteration_caps", "empty grid: no caps here or at the top level");
    }
  }
}

}  // namespace

absl::StatusOr<v1::SweepSpec> ParseSweepSpec(const std::string& text, const std::string& file) {
  v1::SweepSpec spec;
  if (absl::Status s = base::ParseTextProto(text, file, &spec); !s.ok()) return s;
  return spec;
}

absl::StatusOr<v1::SweepSpec> ReadSweepSpec(const std::string& path) {
  // A directory opens and reads as empty, which parses as an empty spec: say what it is.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, " is a directory; SPEC is a SweepSpec textproto file"));
  }
  absl::StatusOr<std::string> text = base::ReadFile(path);
  if (!text.ok()) return text.status();
  return ParseSweepSpec(*text, path);
}

absl::StatusOr<LoadedSweep> LoadSweep(const v1::SweepSpec& spec, const SpecContext& context) {
  Problems problems;
  LoadedSweep loaded;
  loaded.spec = spec;

  if (spec.name().empty()) problems.Add("name", "must not be empty (it names runs/NAME/)");
  if (spec.name().find('/') != std::string::npos) problems.Add("name", "must not contain '/'");
  // In this order, so that the problems are listed as the spec's fields are.
  const std::vector<std::string> suite_names = LoadSuites(spec, &loaded.suites, &problems);
  const std::vector<std::string> method_names =
      LoadMethods(spec, context, &loaded.methods, &problems);
  const std::vector<std::string> config_names =
      LoadEvaluatorConfigs(spec, &loaded.configs, &problems);
  CheckSweepSettings(spec, context, &problems);
  CheckGrids(spec, suite_names, method_names, config_names, &problems);

  if (!problems.empty()) return problems.ToStatus();
  return loaded;
}

std::vector<std::string> ProfilesUsed(const LoadedSweep& sweep) {
  std::set<std::string> used;
  for (const v1::MethodSpec& m : sweep.methods) {
    used.insert(m.generator_profile().empty() ? sweep.spec.generator_profile()
                                              : m.generator_profile());
    if (m.evaluator() == v1::EVALUATOR_SEPARATE) {
      used.insert(m.evaluator_profile().empty() ? sweep.spec.evaluator_profile()
                                                : m.evaluator_profile());
    }
  }
  used.erase("");
  return {used.begin(), used.end()};
}

}  // namespace uavfarm::coordinator
