#include "coordinator/report_caps.h"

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

absl::StatusOr<std::vector<Table>> ConfigurationTables(const ReportCells& cells) {
  std::vector<Table> tables;
  for (const std::string& m : cells.methods()) {
    const auto& configs = cells.configs(m);
    if (configs.size() < 2) continue;
    Table t;
    t.title = absl::StrCat("Evaluator configurations — ", m, " (cap ", cells.headline_cap(), ")");
    t.label = absl::StrCat("configs-", Slug(m));
    t.columns.push_back({"Configuration", scoring::Align::kLeft});
    t.columns.push_back({"Parts", scoring::Align::kLeft});
    t.groups.push_back({"", 2});
    for (const std::string& s : cells.suites()) {
      t.groups.push_back({s, 2});
      t.columns.push_back({"SR"});
      t.columns.push_back({"Completeness"});
    }
    std::vector<std::string> counts;
    for (const std::string& c : configs) {
      std::string parts;
      for (const v1::EvaluatorConfig& ec : cells.spec().evaluator_configs()) {
        if (ec.name() == c) parts = absl::StrJoin(ec.parts(), "+");
      }
      scoring::Row& row = t.AddRow({Cell::Text(c), Cell::Text(parts)});
      for (const std::string& s : cells.suites()) {
        auto cell = cells.Headline(m, s, c);
        if (cell.empty()) {
          row.cells.push_back(Cell::Empty());
          row.cells.push_back(Cell::Empty());
          continue;
        }
        absl::StatusOr<scoring::Aggregate> a = scoring::AggregateEpisodes(Scores(cell));
        if (!a.ok()) return a.status();
        row.cells.push_back(Cell::Percent(a->success_rate).Episodes(cells.EpisodesOf(m, s, c)));
        row.cells.push_back(Cell::Percent(a->completeness).Episodes(cells.EpisodesOf(m, s, c)));
        counts.push_back(absl::StrCat(c, " on ", s, " ", EpisodeCount(cell)));
      }
    }
    t.notes.push_back(absl::StrCat("n (episodes, tasks × repetitions): ",
                                   absl::StrJoin(counts, "; "), "."));
    t.notes.push_back("Interval method: none (point estimates); the paired comparison of "
                      "configurations carries paired intervals.");
    tables.push_back(std::move(t));
  }
  return tables;
}

namespace {

// The caps table of method `m` with configuration `c` on suite `s`, one row per cap in `caps`.
absl::StatusOr<Table> CapTable(const ReportCells& cells, const std::string& m,
                               const std::string& c, const std::string& s,
                               const std::set<int>& caps) {
  Table t;
  const bool several_configs = cells.configs(m).size() > 1;
  t.title = absl::StrCat("Results per iteration cap — ", m,
                         several_configs ? absl::StrCat(" (config ", c, ")") : "", ", ", s);
  t.label =
      absl::StrCat("caps-", Slug(m), several_configs ? "-" + Slug(c) : "", "-", Slug(s));
  for (const char* h : {"Cap", "SR", "SR 95% Wilson", "Completeness",
                        "Completeness 95% bootstrap",
                        cells.synthetic() ? "Modelled LLM time / task (s)"
                                          : "LLM time / task (s)",
                        "Price / task (USD)", "Tokens / task"}) {
    t.columns.push_back({h});
  }
  std::string n_text;
  for (int cap : caps) {
    auto cell = cells.Headline(m, s, c, cap);
    if (n_text.empty()) n_text = EpisodeCount(cell);
    absl::StatusOr<scoring::Aggregate> a = scoring::AggregateEpisodes(
        Scores(cell), cells.Options(absl::StrCat("caps/", m, "/", c, "/", s, "/", cap)));
    if (!a.ok()) return a.status();
    double latency = 0, cost = 0, tokens = 0;
    for (const Outcome* o : cell) {
      latency += o->latency_s;
      cost += o->cost_usd;
      tokens += static_cast<double>(o->tokens);
    }
    const double n = static_cast<double>(cell.size());
    const std::string episodes = cells.EpisodesOf(m, s, c, cap);
    t.AddRow({Cell::Number(cap, 0).Episodes(episodes),
              Cell::Percent(a->success_rate).Episodes(episodes),
              Cell::Range(a->success_wilson.lo, a->success_wilson.hi, 1,
                          scoring::NumberFormat::kPercent),
              Cell::Percent(a->completeness),
              Cell::Range(a->completeness_bootstrap.lo, a->completeness_bootstrap.hi, 1,
                          scoring::NumberFormat::kPercent),
              Cell::Number(latency / n, 2), Cell::Number(cost / n, 4),
              Cell::Number(tokens / n, 0)});
  }
  t.notes.push_back(absl::StrCat(
      "Caps share one run per episode (the loop capped at k is the first k iterations "
      "of the loop capped at ", *caps.rbegin(), "), so the points are paired, not "
      "independent."));
  t.notes.push_back(absl::StrCat(
      "n per cap: ", n_text, " episodes. SR interval: Wilson score 95% over episodes "
      "(treats them as independent); completeness interval: 95% bootstrap percentile, "
      "episodes resampled, B = ", scoring::BootstrapOptions().resamples,
      ". Time, price and tokens are means per episode (one task run)."));
  if (cells.synthetic()) t.notes.push_back(kModelledLatencyNote);
  return t;
}

}  // namespace

absl::StatusOr<std::vector<Table>> CapTables(const ReportCells& cells) {
  std::vector<Table> tables;
  for (const std::string& m : cells.methods()) {
    for (const std::string& c : cells.configs(m)) {
      for (const std::string& s : cells.suites()) {
        const std::set<int> caps = cells.Caps(m, s, c);
        if (caps.size() < 2) continue;
        absl::StatusOr<Table> t = CapTable(cells, m, c, s, caps);
        if (!t.ok()) return t.status();
        tables.push_back(*std::move(t));
      }
    }
  }
  return tables;
}

}  // namespace uavfarm::coordinator::report_internal
