// The cells of a finished sweep that the report's tables and figures are computed from: one
// Outcome per (episode, cap) of every episode that completed, grouped by method, suite,
// evaluator configuration and iteration cap.
//
// ReportCells fixes the report's order (suites in first-seen order, methods and configurations
// in spec order) and its headline cell: a method's headline configuration (the spec's
// headline_config when the method ran it, else its last configuration in spec order) at the
// headline cap (the spec's headline_cap, else its largest cap). Every part of the report reads
// the same cells, so the tables and figures agree.
//
// Internal to the report (report.h is the contract). Thread-compatible: it only reads after
// construction, so the report's parts run on one instance side by side.
#ifndef UAVFARM_COORDINATOR_REPORT_CELLS_H_
#define UAVFARM_COORDINATOR_REPORT_CELLS_H_

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/string_view.h"
#include "scoring/metrics.h"
#include "scoring/stats.h"
#include "uavfarm/v1/farm.pb.h"

namespace uavfarm::coordinator::report_internal {

// One episode's outcome at one cap.
struct Outcome {
  std::string suite, task_id, method, config;
  v1::Complexity complexity = v1::COMPLEXITY_UNSPECIFIED;
  int repetition = 0, cap = 0, correct = 0, expected = 0;
  double completeness = 0, latency_s = 0, cost_usd = 0;
  bool success = false;
  int64_t tokens = 0;
};

// The outcome of episode `e` at the cap of `c`, one of its cap results.
Outcome OutcomeOf(const v1::EpisodeSpec& e, const v1::CapResult& c);

std::vector<scoring::EpisodeScore> Scores(const std::vector<const Outcome*>& outcomes);

// "60 (20 × 3)" or, when some repetitions are missing, "59 over 20 tasks".
std::string EpisodeCount(const std::vector<const Outcome*>& cell);

// A figure series with only its name set (the values are appended while the cells are read).
template <typename Series>
Series Named(std::string name) {
  Series s;
  s.name = std::move(name);
  return s;
}

class ReportCells {
 public:
  // `spec` must outlive the cells.
  ReportCells(const v1::SweepSpec& spec, std::vector<Outcome> outcomes, bool synthetic);

  const v1::SweepSpec& spec() const { return spec_; }
  const std::vector<Outcome>& outcomes() const { return all_; }
  // Some reply came from the synthetic provider: figures carry the banner and latencies are
  // labelled modelled.
  bool synthetic() const { return synthetic_; }
  const std::vector<std::string>& suites() const { return suites_; }
  const std::vector<std::string>& methods() const { return methods_; }
  int headline_cap() const { return headline_cap_; }
  const std::string& headline_config(const std::string& method) const {
    return headline_config_.at(method);
  }
  // The evaluator configurations `method` ran, in spec order.
  const std::vector<std::string>& configs(const std::string& method) const {
    return configs_.at(method);
  }

  // Outcomes of one cell; the configuration and cap default to the headline ones.
  std::vector<const Outcome*> Headline(const std::string& method, const std::string& suite,
                                       const std::string& config = "", int cap = -1) const;

  // The `uavfarm episodes` filters naming the episodes of a cell (Cell::episodes); the
  // configuration and cap default to the headline ones.
  std::string EpisodesOf(const std::string& method, const std::string& suite,
                         const std::string& config = "", int cap = -1,
                         const std::string& task = "", bool failed = false) const;

  // Summary options whose bootstrap seed derives from the sweep seed and `label`.
  scoring::SummaryOptions Options(absl::string_view label) const;

  // The method's name, with its headline configuration when it ran several.
  std::string MethodLabel(const std::string& method) const;

  // The caps `method` ran with `config` on `suite`.
  std::set<int> Caps(const std::string& method, const std::string& suite,
                     const std::string& config) const;

  // Whether some task of `suite` has a complexity label.
  bool HasComplexity(const std::string& suite) const;

  // The tasks of `suite`, in first-seen order.
  std::vector<std::string> Tasks(const std::string& suite) const;

 private:
  const v1::SweepSpec& spec_;
  std::vector<Outcome> all_;
  bool synthetic_ = false;
  std::vector<std::string> suites_, methods_;
  int headline_cap_ = 0;
  std::map<std::string, std::string> headline_config_;
  std::map<std::string, std::vector<std::string>> configs_;
};

}  // namespace uavfarm::coordinator::report_internal

#endif  // UAVFARM_COORDINATOR_REPORT_CELLS_H_
