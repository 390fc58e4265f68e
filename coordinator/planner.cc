#include "coordinator/planner.h"

#include <algorithm>
#include <map>
#include <regex>
#include <set>
#include <tuple>

#include "absl/status/status.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "coordinator/ids.h"
#include "google/protobuf/util/message_differencer.h"
#include "sim_worker/episode/methods.h"

namespace uavfarm::coordinator {
namespace {

bool IsRangeList(const std::string& filter) {
  return filter.find_first_not_of("0123456789,- ") == std::string::npos;
}

absl::StatusOr<std::vector<int>> ParseRanges(const std::string& filter, const v1::Suite& suite) {
  const int count = suite.tasks_size();
  std::set<int> picked;
  for (absl::string_view part : absl::StrSplit(filter, ',', absl::SkipWhitespace())) {
    part = absl::StripAsciiWhitespace(part);
    std::vector<absl::string_view> ends = absl::StrSplit(part, '-');
    int lo = 0, hi = 0;
    if (ends.size() > 2 || !absl::SimpleAtoi(ends[0], &lo) ||
        !absl::SimpleAtoi(ends.back(), &hi) || lo < 1 || hi < lo) {
      return absl::InvalidArgumentError(
          absl::StrCat("task_filter: '", part, "' is not a 1-based position or range like 2-5"));
    }
    if (hi > count) {
      // Clamping would run fewer tasks than the spec says without a word.
      return absl::InvalidArgumentError(absl::StrCat(
          "task_filter: '", part, "' reaches past the end of suite '", suite.name(),
          "', which has ", count, " tasks (positions 1-", count, ")"));
    }
    for (int i = lo; i <= hi; ++i) picked.insert(i - 1);
  }
  return std::vector<int>(picked.begin(), picked.end());
}

// One cell of the grid without its cap.
struct CellKey {
  int suite, task, method, config, repetition, cap;  // cap = -1 unless independent caps.
  bool operator<(const CellKey& o) const {
    return std::tie(suite, task, method, config, repetition, cap) <
           std::tie(o.suite, o.task, o.method, o.config, o.repetition, o.cap);
  }
};

std::vector<int> AllIndices(int n) {
  std::vector<int> v(n);
  for (int i = 0; i < n; ++i) v[i] = i;
  return v;
}

template <typename T, typename NameOf>
std::vector<int> IndicesByName(const google::protobuf::RepeatedPtrField<std::string>& names,
                               const std::vector<T>& items, NameOf name_of) {
  if (names.empty()) return AllIndices(static_cast<int>(items.size()));
  std::vector<int> out;
  for (const std::string& n : names) {
    for (size_t i = 0; i < items.size(); ++i) {
      if (name_of(items[i]) == n) out.push_back(static_cast<int>(i));
    }
  }
  return out;
}

}  // namespace

std::string SweepIdFor(const v1::SweepSpec& spec) {
  std::string bytes;
  google::protobuf::io::StringOutputStream stream(&bytes);
  {
    google::protobuf::io::CodedOutputStream out(&stream);
    out.SetSerializationDeterministic(true);
    spec.SerializeToCodedStream(&out);
  }
  return absl::StrCat(spec.name(), "-", Sha256Hex(bytes).substr(0, 10));
}

v1::ScoringSpec ScoringFor(const v1::ScoringSpec& scoring, const v1::MethodSpec& method) {
  v1::ScoringSpec merged = scoring;
  merged.MergeFrom(method.scoring());
  return merged;
}

int ScoringVariantBase(const std::vector<v1::MethodSpec>& methods, int index) {
  const v1::MethodSpec& variant = methods[index];
  if (!variant.has_scoring()) return -1;
  auto without_name_and_scoring = [](v1::MethodSpec m) {
    m.clear_name();
    m.clear_scoring();
    return m;
  };
  const v1::MethodSpec stripped = without_name_and_scoring(variant);
  for (int i = 0; i < static_cast<int>(methods.size()); ++i) {
    if (i == index || methods[i].has_scoring()) continue;
    if (google::protobuf::util::MessageDifferencer::Equals(
            stripped, without_name_and_scoring(methods[i]))) {
      return i;
    }
  }
  return -1;
}

absl::StatusOr<std::vector<int>> SelectTasks(const v1::Suite& suite, const std::string& filter) {
  if (filter.empty()) return AllIndices(suite.tasks_size());
  if (IsRangeList(filter)) return ParseRanges(filter, suite);
  std::regex re;
  try {
    re = std::regex(filter);
  } catch (const std::regex_error& e) {
    return absl::InvalidArgumentError(
        absl::StrCat("task_filter: '", filter, "' is not a valid regular expression"));
  }
  std::vector<int> out;
  for (int i = 0; i < suite.tasks_size(); ++i) {
    if (std::regex_search(suite.tasks(i).id(), re)) out.push_back(i);
  }
  return out;
}

namespace {

// A method that takes no evaluator configurations runs once under its own prompt parts.
constexpr int kOwnConfig = -1;

// What the grids hold by their dimensions, before a cell is built (double: a product of
// int32 dimensions can pass any integer type). Exact for one grid; overlapping grids share
// cells, so for several it is an upper bound and the cells are counted while expanding.
double DimensionCount(const LoadedSweep& sweep, const std::vector<v1::Grid>& grids,
                      const std::vector<std::vector<int>>& tasks_of_suite) {
  const v1::SweepSpec& spec = sweep.spec;
  double dimension_count = 0;
  for (const v1::Grid& grid : grids) {
    const int reps = grid.repetitions() > 0 ? grid.repetitions() : spec.repetitions();
    const auto& caps = grid.iteration_caps().empty() ? spec.iteration_caps()
                                                     : grid.iteration_caps();
    const std::set<int> distinct_caps(caps.begin(), caps.end());
    const std::vector<int> suites = IndicesByName(
        grid.suites(), sweep.suites, [](const v1::Suite& s) { return s.name(); });
    const std::vector<int> methods = IndicesByName(
        grid.methods(), sweep.methods, [](const v1::MethodSpec& m) { return m.name(); });
    const size_t configs = grid.evaluator_configs().empty()
                               ? sweep.configs.size()
                               : static_cast<size_t>(grid.evaluator_configs_size());
    double tasks = 0, runs_per_task = 0;
    for (int s : suites) tasks += static_cast<double>(tasks_of_suite[s].size());
    for (int m : methods) {
      runs_per_task += episode::TakesEvaluatorConfigs(sweep.methods[m]) && configs > 0
                           ? static_cast<double>(configs) : 1.0;
    }
    dimension_count += tasks * runs_per_task * std::max(reps, 0) *
                       (spec.independent_caps() ? static_cast<double>(distinct_caps.size())
                                                : (distinct_caps.empty() ? 0.0 : 1.0));
  }
  return dimension_count;
}

// The episode of grid cell `key` that reports `caps`; `variant_base` is the method whose seeds a
// scoring variant draws (-1: its own).
v1::EpisodeSpec EpisodeOf(const LoadedSweep& sweep, const std::string& sweep_id,
                          const CellKey& key, const std::set<int>& caps, int variant_base) {
  const v1::SweepSpec& spec = sweep.spec;
  const v1::Suite& suite = sweep.suites[key.suite];
  const v1::Task& task = suite.tasks(key.task);
  const v1::MethodSpec& method = sweep.methods[key.method];
  v1::EvaluatorConfig config;
  if (key.config == kOwnConfig) {
    config.set_name("own");
    *config.mutable_parts() = method.evaluator_parts();
  } else {
    config = sweep.configs[key.config];
  }
  std::vector<std::string> coords = {suite.name(), task.id(), method.name(), config.name(),
                                     absl::StrCat(key.repetition)};
  if (key.cap >= 0) coords.push_back(absl::StrCat("cap", key.cap));

  v1::EpisodeSpec e;
  std::vector<std::string> id_parts = {sweep_id};
  id_parts.insert(id_parts.end(), coords.begin(), coords.end());
  e.set_episode_id(DeriveId(id_parts));
  e.set_sweep_id(sweep_id);
  *e.mutable_task() = task;
  e.set_suite(suite.name());
  e.set_repetition(key.repetition);
  *e.mutable_method() = method;
  if (e.method().generator_profile().empty()) {
    e.mutable_method()->set_generator_profile(spec.generator_profile());
  }
  if (e.method().evaluator_profile().empty()) {
    e.mutable_method()->set_evaluator_profile(spec.evaluator_profile());
  }
  *e.mutable_evaluator_config() = config;
  e.set_iteration_cap(*caps.rbegin());
  for (int cap : caps) e.add_report_caps(cap);
  std::vector<std::string> seed_parts = {absl::StrCat(spec.seed())};
  seed_parts.insert(seed_parts.end(), coords.begin(), coords.end());
  // A scoring variant draws its base's seeds: the same first generation, so a difference
  // between the two comes from how the scripts were run, observed and scored.
  if (variant_base >= 0) seed_parts[3] = sweep.methods[variant_base].name();
  e.set_seed(DeriveSeed(seed_parts));
  *e.mutable_sim() = spec.sim();
  *e.mutable_limits() = spec.limits();
  *e.mutable_scoring() = ScoringFor(spec.scoring(), method);
  return e;
}

}  // namespace

absl::StatusOr<std::vector<v1::EpisodeSpec>> PlanEpisodes(const LoadedSweep& sweep,
                                                          const std::string& sweep_id,
                                                          int64_t max_episodes) {
  const v1::SweepSpec& spec = sweep.spec;
  std::vector<std::vector<int>> tasks_of_suite;
  for (const v1::Suite& suite : sweep.suites) {
    absl::StatusOr<std::vector<int>> picked = SelectTasks(suite, spec.task_filter());
    if (!picked.ok()) return picked.status();
    tasks_of_suite.push_back(*std::move(picked));
  }

  std::vector<v1::Grid> grids(spec.grids().begin(), spec.grids().end());
  if (grids.empty()) grids.emplace_back();

  const double dimension_count = DimensionCount(sweep, grids, tasks_of_suite);
  auto too_many = [&](absl::string_view count) {
    return absl::InvalidArgumentError(absl::StrCat(
        "the sweep expands to ", count, " episodes (tasks x methods x evaluator configurations "
        "x repetitions", spec.independent_caps() ? " x caps" : "", "), above the bound of ",
        max_episodes, " episodes per sweep; shrink the grid (repetitions, task_filter, grids) "
        "or raise the bound (--max_episodes)"));
  };
  if (dimension_count > static_cast<double>(max_episodes) && grids.size() == 1) {
    return too_many(absl::StrFormat("%.0f", dimension_count));
  }

  std::map<CellKey, std::set<int>> cells;
  bool over = false;
  for (const v1::Grid& grid : grids) {
    if (over) break;
    const int reps = grid.repetitions() > 0 ? grid.repetitions() : spec.repetitions();
    const auto& caps = grid.iteration_caps().empty() ? spec.iteration_caps()
                                                     : grid.iteration_caps();
    const std::vector<int> suites = IndicesByName(
        grid.suites(), sweep.suites, [](const v1::Suite& s) { return s.name(); });
    const std::vector<int> methods = IndicesByName(
        grid.methods(), sweep.methods, [](const v1::MethodSpec& m) { return m.name(); });
    const std::vector<int> configs = IndicesByName(
        grid.evaluator_configs(), sweep.configs,
        [](const v1::EvaluatorConfig& c) { return c.name(); });
    for (int s : suites) {
      for (int t : tasks_of_suite[s]) {
        for (int m : methods) {
          std::vector<int> method_configs = {kOwnConfig};
          if (episode::TakesEvaluatorConfigs(sweep.methods[m]) && !configs.empty()) {
            method_configs = configs;
          }
          for (int c : method_configs) {
            for (int r = 0; r < reps && !over; ++r) {
              for (int cap : caps) {
                CellKey key{s, t, m, c, r, spec.independent_caps() ? cap : -1};
                cells[key].insert(cap);
              }
              // Several grids: stop as soon as the union is known to be too large.
              over = static_cast<int64_t>(cells.size()) > max_episodes;
            }
          }
        }
      }
    }
  }
  if (over) {
    return too_many(absl::StrFormat("more than %d (up to %.0f)", max_episodes, dimension_count));
  }
  if (cells.empty()) {
    return absl::InvalidArgumentError(
        "the grid is empty: no task, method, repetition and cap combination selected");
  }

  std::vector<int> variant_base;
  for (int m = 0; m < static_cast<int>(sweep.methods.size()); ++m) {
    variant_base.push_back(ScoringVariantBase(sweep.methods, m));
  }
  std::vector<v1::EpisodeSpec> episodes;
  episodes.reserve(cells.size());
  for (const auto& [key, caps] : cells) {
    episodes.push_back(EpisodeOf(sweep, sweep_id, key, caps, variant_base[key.method]));
  }
  return episodes;
}

}  // namespace uavfarm::coordinator
