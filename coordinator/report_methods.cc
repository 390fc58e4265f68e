#include "coordinator/report_methods.h"

#include <algorithm>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "coordinator/report_labels.h"
#include "scoring/report_tables.h"
#include "scoring/stats.h"

namespace uavfarm::coordinator::report_internal {

using scoring::Cell;
using scoring::Table;

absl::StatusOr<Table> MethodSummaryTable(const ReportCells& cells) {
  Table t;
  t.title =
      absl::StrCat("Success rate and completeness per method (cap ", cells.headline_cap(), ")");
  t.label = "methods";
  t.columns.push_back({"Method", scoring::Align::kLeft});
  for (const std::string& s : cells.suites()) {
    t.groups.push_back({s, 4});
    t.columns.push_back({"SR"});
    t.columns.push_back({"SR 95% Wilson"});
    t.columns.push_back({"Completeness"});
    t.columns.push_back({"Completeness 95% bootstrap"});
  }
  t.groups.insert(t.groups.begin(), scoring::ColumnGroup{"", 1});
  std::map<std::string, std::vector<std::string>> counts;
  for (const std::string& m : cells.methods()) {
    scoring::Row& row = t.AddRow({Cell::Text(cells.MethodLabel(m))});
    for (const std::string& s : cells.suites()) {
      auto cell = cells.Headline(m, s);
      if (cell.empty()) {
        row.cells.insert(row.cells.end(), 4, Cell::Empty());
        continue;
      }
      // The caps table's seed for this cell, so both print the same interval.
      absl::StatusOr<scoring::Aggregate> a = scoring::AggregateEpisodes(
          Scores(cell), cells.Options(absl::StrCat("caps/", m, "/", cells.headline_config(m),
                                                   "/", s, "/", cells.headline_cap())));
      if (!a.ok()) return a.status();
      row.cells.push_back(Cell::Percent(a->success_rate).Episodes(cells.EpisodesOf(m, s)));
      row.cells.push_back(Cell::Range(a->success_wilson.lo, a->success_wilson.hi, 1,
                                      scoring::NumberFormat::kPercent));
      row.cells.push_back(Cell::Percent(a->completeness).Episodes(cells.EpisodesOf(m, s)));
      row.cells.push_back(Cell::Range(a->completeness_bootstrap.lo,
                                      a->completeness_bootstrap.hi, 1,
                                      scoring::NumberFormat::kPercent));
      counts[s].push_back(absl::StrCat(m, " ", EpisodeCount(cell)));
    }
  }
  for (const std::string& s : cells.suites()) {
    t.notes.push_back(absl::StrCat("n on ", s, " (episodes, tasks × repetitions): ",
                                   absl::StrJoin(counts[s], "; "), "."));
  }
  t.notes.push_back("SR = share of episodes with completeness 1; means over tasks × repetitions.");
  t.notes.push_back(absl::StrCat(
      "Interval method: SR 95% Wilson score over episodes (treats them as independent); "
      "completeness 95% bootstrap percentile, episodes resampled, B = ",
      scoring::BootstrapOptions().resamples,
      ". Differences between methods: the paired comparison tables."));
  return t;
}

absl::StatusOr<std::vector<Table>> TaskSpreadTables(const ReportCells& cells) {
  std::vector<Table> tables;
  for (const std::string& s : cells.suites()) {
    std::vector<scoring::MethodTaskSpread> spreads;
    std::vector<std::string> spread_methods;  // The method of each spread.
    std::vector<std::string> counts;
    int reps = 0;
    for (const std::string& m : cells.methods()) {
      auto cell = cells.Headline(m, s);
      if (cell.empty()) continue;
      counts.push_back(absl::StrCat(m, " ", EpisodeCount(cell)));
      const auto options = cells.Options(absl::StrCat("spread/", s, "/", m));
      absl::StatusOr<std::vector<scoring::TaskSummary>> tasks =
          scoring::SummarizeTasks(Scores(cell), options);
      if (!tasks.ok()) return tasks.status();
      absl::StatusOr<scoring::Aggregate> overall =
          scoring::AggregateEpisodes(Scores(cell), options);
      if (!overall.ok()) return overall.status();
      for (const auto& task : *tasks) reps = std::max(reps, task.repetitions);
      spreads.push_back({cells.MethodLabel(m), *std::move(tasks), *overall});
      spread_methods.push_back(m);
    }
    if (spreads.empty() || reps < 2) continue;
    const std::vector<std::string>& methods = cells.methods();
    const bool has_clgsce = std::find(methods.begin(), methods.end(), "clgsce") != methods.end();
    absl::StatusOr<Table> t = scoring::TaskSpreadTable(
        absl::StrCat("Per-task standard deviation and 95% interval of completeness — ", s),
        spreads, cells.Options("spread"), has_clgsce ? cells.MethodLabel("clgsce") : "");
    if (!t.ok()) continue;  // Methods ran on different tasks: no common table.
    t->label = absl::StrCat("spread-", Slug(s));
    // Each task's cells stand for that task's repetitions; the overall row for all of them.
    for (size_t r = 0; r < t->rows.size(); ++r) {
      const bool overall = r + 1 == t->rows.size();
      const std::string task = overall ? "" : t->rows[r].cells[0].text;
      for (size_t k = 0; k < spread_methods.size(); ++k) {
        const std::string episodes = cells.EpisodesOf(spread_methods[k], s, "", -1, task);
        t->rows[r].cells[1 + 2 * k].Episodes(episodes);
        t->rows[r].cells[2 + 2 * k].Episodes(episodes);
      }
    }
    t->notes.insert(t->notes.begin(), absl::StrCat("n per method (episodes, tasks × "
                                                   "repetitions): ",
                                                   absl::StrJoin(counts, "; "), "."));
    tables.push_back(*std::move(t));
  }
  return tables;
}

}  // namespace uavfarm::coordinator::report_internal
