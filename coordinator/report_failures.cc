#include "coordinator/report_failures.h"

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "coordinator/report_labels.h"
#include "scoring/stats.h"

namespace uavfarm::coordinator::report_internal {

using scoring::Cell;
using scoring::Table;

namespace {

// "m 60 (20 × 3)" for each method that has a headline cell on suite `s`.
std::vector<std::string> MethodCounts(const ReportCells& cells, const std::string& s) {
  std::vector<std::string> counts;
  for (const std::string& m : cells.methods()) {
    auto cell = cells.Headline(m, s);
    if (!cell.empty()) counts.push_back(absl::StrCat(m, " ", EpisodeCount(cell)));
  }
  return counts;
}

Table FailedCompletenessTable(const ReportCells& cells, const std::string& s,
                              const std::vector<std::string>& counts) {
  Table t;
  t.title = absl::StrCat("Mean completeness of failed episodes per complexity — ", s);
  t.label = absl::StrCat("failed-complexity-", Slug(s));
  t.columns.push_back({"Method", scoring::Align::kLeft});
  for (v1::Complexity c : kComplexityLevels) t.columns.push_back({ComplexityLabel(c)});
  t.columns.push_back({"Overall"});
  t.columns.push_back({"Failed episodes"});
  t.columns.push_back({"Failed tasks"});
  for (const std::string& m : cells.methods()) {
    auto cell = cells.Headline(m, s);
    if (cell.empty()) continue;
    scoring::Row& row = t.AddRow({Cell::Text(cells.MethodLabel(m))});
    std::vector<double> all_failed;
    std::set<std::string> failed_tasks;
    for (v1::Complexity c : kComplexityLevels) {
      std::vector<double> failed;
      for (const Outcome* o : cell) {
        if (o->complexity == c && !o->success) failed.push_back(o->completeness);
      }
      row.cells.push_back(failed.empty() ? Cell::Text("—")
                                         : Cell::Percent(scoring::Mean(failed)));
    }
    for (const Outcome* o : cell) {
      if (!o->success) {
        all_failed.push_back(o->completeness);
        failed_tasks.insert(o->task_id);
      }
    }
    const std::string failed_episodes = cells.EpisodesOf(m, s, "", -1, "", /*failed=*/true);
    row.cells.push_back(all_failed.empty() ? Cell::Text("—")
                                           : Cell::Percent(scoring::Mean(all_failed))
                                                 .Episodes(failed_episodes));
    row.cells.push_back(
        Cell::Number(static_cast<double>(all_failed.size()), 0).Episodes(failed_episodes));
    row.cells.push_back(
        Cell::Number(static_cast<double>(failed_tasks.size()), 0).Episodes(failed_episodes));
  }
  t.notes.push_back("A failed episode has completeness < 1; a failed task has at least one.");
  t.notes.push_back(absl::StrCat("n (episodes, tasks × repetitions): ",
                                 absl::StrJoin(counts, "; "),
                                 "; each mean is over that method's failed episodes."));
  t.notes.push_back("Interval method: none (means of failed episodes, cap " +
                    absl::StrCat(cells.headline_cap()) + ").");
  return t;
}

// Failure counts per task (the paper's failure-count figure as a table).
Table FailuresPerTaskTable(const ReportCells& cells, const std::string& s,
                           const std::vector<std::string>& counts) {
  Table f;
  f.title = absl::StrCat("Failed repetitions per task — ", s);
  f.label = absl::StrCat("failures-per-task-", Slug(s));
  f.columns.push_back({"Task", scoring::Align::kLeft});
  f.columns.push_back({"Complexity", scoring::Align::kLeft});
  for (const std::string& m : cells.methods()) f.columns.push_back({cells.MethodLabel(m)});
  std::map<std::string, v1::Complexity> level;
  for (const Outcome& o : cells.outcomes()) {
    if (o.suite == s) level[o.task_id] = o.complexity;
  }
  for (const std::string& task : cells.Tasks(s)) {
    scoring::Row& row = f.AddRow({Cell::Text(task), Cell::Text(ComplexityLabel(level[task]))});
    for (const std::string& m : cells.methods()) {
      int failures = 0;
      for (const Outcome* o : cells.Headline(m, s)) {
        failures += (o->task_id == task && !o->success);
      }
      row.cells.push_back(
          Cell::Number(failures, 0).Episodes(cells.EpisodesOf(m, s, "", -1, task)));
    }
  }
  f.notes.push_back(absl::StrCat("n per cell: the repetitions of that task by that method (",
                                 absl::StrJoin(counts, "; "), "), cap ", cells.headline_cap(),
                                 "."));
  f.notes.push_back("Interval method: none (counts of repetitions with completeness < 1).");
  return f;
}

}  // namespace

absl::StatusOr<std::vector<Table>> FailureTables(const ReportCells& cells) {
  std::vector<Table> tables;
  for (const std::string& s : cells.suites()) {
    if (!cells.HasComplexity(s)) continue;
    const std::vector<std::string> counts = MethodCounts(cells, s);
    tables.push_back(FailedCompletenessTable(cells, s, counts));
    tables.push_back(FailuresPerTaskTable(cells, s, counts));
  }
  return tables;
}

}  // namespace uavfarm::coordinator::report_internal
