#include "coordinator/report_cells.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace uavfarm::coordinator::report_internal {
namespace {

scoring::EpisodeScore Score(const Outcome& o) {
  return scoring::MakeEpisodeScore(o.task_id, o.repetition, o.correct, o.expected);
}

// `value` percent-encoded for a query string (RFC 3986 unreserved characters kept).
std::string QueryValue(absl::string_view value) {
  std::string out;
  for (unsigned char c : value) {
    if (absl::ascii_isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out.push_back(static_cast<char>(c));
    } else {
      absl::StrAppendFormat(&out, "%%%02X", c);
    }
  }
  return out;
}

// Ordered unique values, in first-seen order.
template <typename F>
std::vector<std::string> Distinct(const std::vector<Outcome>& all, F key) {
  std::vector<std::string> out;
  for (const Outcome& o : all) {
    const std::string k = key(o);
    if (std::find(out.begin(), out.end(), k) == out.end()) out.push_back(k);
  }
  return out;
}

}  // namespace

Outcome OutcomeOf(const v1::EpisodeSpec& e, const v1::CapResult& c) {
  Outcome o;
  o.suite = e.suite();
  o.task_id = e.task().id();
  o.method = e.method().name();
  o.config = e.evaluator_config().name();
  o.complexity = e.task().complexity();
  o.repetition = e.repetition();
  o.cap = c.cap();
  o.expected = c.expected() > 0 ? c.expected() : e.task().ground_truth_size();
  // Older records carry only the fraction; recover the count it came from.
  o.correct = c.expected() > 0 ? c.correct()
                               : static_cast<int>(std::lround(c.completeness() * o.expected));
  o.completeness = c.completeness();
  o.success = c.success();
  o.latency_s = c.latency_s();
  o.cost_usd = c.cost_usd();
  o.tokens = c.tokens();
  return o;
}

std::vector<scoring::EpisodeScore> Scores(const std::vector<const Outcome*>& outcomes) {
  std::vector<scoring::EpisodeScore> s;
  s.reserve(outcomes.size());
  for (const Outcome* o : outcomes) s.push_back(Score(*o));
  return s;
}

std::string EpisodeCount(const std::vector<const Outcome*>& cell) {
  std::map<std::string, int> per_task;
  for (const Outcome* o : cell) ++per_task[o->task_id];
  int lo = 1 << 30, hi = 0;
  for (const auto& [task, n] : per_task) lo = std::min(lo, n), hi = std::max(hi, n);
  if (lo == hi) return absl::StrCat(cell.size(), " (", per_task.size(), " × ", hi, ")");
  return absl::StrCat(cell.size(), " over ", per_task.size(), " tasks");
}

ReportCells::ReportCells(const v1::SweepSpec& spec, std::vector<Outcome> outcomes,
                         bool synthetic)
    : spec_(spec), all_(std::move(outcomes)), synthetic_(synthetic) {
  suites_ = Distinct(all_, [](const Outcome& o) { return o.suite; });
  for (const v1::MethodSpec& m : spec.methods()) {
    for (const Outcome& o : all_) {
      if (o.method == m.name()) {
        methods_.push_back(m.name());
        break;
      }
    }
  }
  headline_cap_ = spec.headline_cap();
  if (headline_cap_ == 0) {
    for (int c : spec.iteration_caps()) headline_cap_ = std::max(headline_cap_, c);
    if (spec.iteration_caps().empty()) {
      for (const Outcome& o : all_) headline_cap_ = std::max(headline_cap_, o.cap);
    }
  }
  for (const std::string& m : methods_) {
    std::vector<std::string> configs;
    for (const Outcome& o : all_) {
      if (o.method == m && std::find(configs.begin(), configs.end(), o.config) == configs.end())
        configs.push_back(o.config);
    }
    // Spec order, not the order episodes happened to land in.
    std::stable_sort(configs.begin(), configs.end(),
                     [&spec](const std::string& a, const std::string& b) {
                       auto rank = [&spec](const std::string& name) {
                         for (int i = 0; i < spec.evaluator_configs_size(); ++i) {
                           if (spec.evaluator_configs(i).name() == name) return i;
                         }
                         return spec.evaluator_configs_size();  // "own" and unknown last.
                       };
                       return rank(a) < rank(b);
                     });
    std::string pick = configs.empty() ? "" : configs.back();
    // The last configuration in spec order, or the one the spec names.
    for (const v1::EvaluatorConfig& c : spec.evaluator_configs()) {
      if (std::find(configs.begin(), configs.end(), c.name()) != configs.end()) pick = c.name();
    }
    if (!spec.headline_config().empty() &&
        std::find(configs.begin(), configs.end(), spec.headline_config()) != configs.end()) {
      pick = spec.headline_config();
    }
    headline_config_[m] = pick;
    configs_[m] = configs;
  }
}

std::vector<const Outcome*> ReportCells::Headline(const std::string& method,
                                                  const std::string& suite,
                                                  const std::string& config, int cap) const {
  const std::string& want_config = config.empty() ? headline_config_.at(method) : config;
  const int want_cap = cap < 0 ? headline_cap_ : cap;
  std::vector<const Outcome*> out;
  for (const Outcome& o : all_) {
    if (o.method == method && o.suite == suite && o.config == want_config && o.cap == want_cap)
      out.push_back(&o);
  }
  return out;
}

std::string ReportCells::EpisodesOf(const std::string& method, const std::string& suite,
                                    const std::string& config, int cap, const std::string& task,
                                    bool failed) const {
  std::string query = absl::StrCat(
      "method=", QueryValue(method), "&suite=", QueryValue(suite), "&config=",
      QueryValue(config.empty() ? headline_config_.at(method) : config),
      "&cap=", cap < 0 ? headline_cap_ : cap);
  if (!task.empty()) absl::StrAppend(&query, "&task=", QueryValue(task));
  if (failed) absl::StrAppend(&query, "&failed=1");
  return query;
}

scoring::SummaryOptions ReportCells::Options(absl::string_view label) const {
  scoring::SummaryOptions options;
  options.seed = scoring::DeriveSeed(spec_.seed(), label);
  return options;
}

std::string ReportCells::MethodLabel(const std::string& method) const {
  if (configs_.at(method).size() > 1) {
    return absl::StrCat(method, " (config ", headline_config_.at(method), ")");
  }
  return method;
}

std::set<int> ReportCells::Caps(const std::string& method, const std::string& suite,
                                const std::string& config) const {
  std::set<int> caps;
  for (const Outcome& o : all_) {
    if (o.method == method && o.config == config && o.suite == suite) caps.insert(o.cap);
  }
  return caps;
}

bool ReportCells::HasComplexity(const std::string& suite) const {
  bool labelled = false;
  for (const Outcome& o : all_) labelled |= (o.suite == suite && o.complexity != 0);
  return labelled;
}

std::vector<std::string> ReportCells::Tasks(const std::string& suite) const {
  std::vector<std::string> tasks;
  for (const Outcome& o : all_) {
    if (o.suite == suite && std::find(tasks.begin(), tasks.end(), o.task_id) == tasks.end())
      tasks.push_back(o.task_id);
  }
  return tasks;
}

}  // namespace uavfarm::coordinator::report_internal
