#include "coordinator/report_paired.h"

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"
#include "coordinator/planner.h"
#include "coordinator/report_labels.h"
#include "scoring/stats.h"
#include "sim_worker/episode/methods.h"

namespace uavfarm::coordinator::report_internal {
namespace {

using scoring::Cell;
using scoring::Table;

// Keeps only the (task, repetition) slots both sides have, so a failed episode on one side
// drops that slot from the comparison instead of the whole comparison.
void CommonSlots(std::vector<const Outcome*>* a, std::vector<const Outcome*>* b) {
  auto slots = [](const std::vector<const Outcome*>& v) {
    std::set<std::pair<std::string, int>> s;
    for (const Outcome* o : v) s.insert({o->task_id, o->repetition});
    return s;
  };
  const auto sa = slots(*a), sb = slots(*b);
  auto keep = [](std::vector<const Outcome*>* v,
                 const std::set<std::pair<std::string, int>>& other) {
    v->erase(std::remove_if(v->begin(), v->end(),
                            [&](const Outcome* o) {
                              return !other.count({o->task_id, o->repetition});
                            }),
             v->end());
  };
  keep(a, sb);
  keep(b, sa);
}

Table PairedTable(std::string title, std::string label) {
  Table t;
  t.title = std::move(title);
  t.label = std::move(label);
  for (const char* h : {"A", "B", "ΔSR", "ΔSR 95% paired bootstrap", "ΔSR task-clustered SE",
                        "ΔCompleteness", "ΔCompleteness 95% paired bootstrap",
                        "ΔCompleteness task-clustered SE", "McNemar p",
                        "Discordant (A only / B only)", "n (slots / tasks)"}) {
    t.columns.push_back({h, absl::string_view(h).size() == 1 ? scoring::Align::kLeft
                                                              : scoring::Align::kRight});
  }
  return t;
}

void PairedNotes(Table* t) {
  t->notes.push_back(absl::StrCat(
      "Δ = A − B over the (task, repetition) slots both sides completed; n = those slots and "
      "their tasks. Interval method: 95% paired bootstrap percentile, tasks resampled "
      "(B = ", scoring::BootstrapOptions().resamples, "). Task-clustered SE: cluster-robust "
      "standard error of the mean slot difference, cluster = task (docs/statistics.md)."));
  t->notes.push_back("McNemar: exact, two-sided, on per-episode success (treats slots as "
                     "independent; read it with the clustered SE).");
}

// Appends the row comparing `a` with `b` on their common slots; no row when they share none.
void AddPairedRow(const ReportCells& cells, Table* t, const std::string& a_label,
                  const std::string& b_label, std::vector<const Outcome*> a,
                  std::vector<const Outcome*> b, const std::string& seed_label) {
  CommonSlots(&a, &b);
  if (a.empty() || b.empty()) return;
  absl::StatusOr<scoring::MethodComparison> cmp =
      scoring::CompareMethods(Scores(a), Scores(b), cells.Options(seed_label));
  if (!cmp.ok()) return;  // Not the same slots: no paired comparison.
  std::map<std::pair<std::string, int>, const Outcome*> b_slot;
  for (const Outcome* o : b) b_slot[{o->task_id, o->repetition}] = o;
  std::map<std::string, size_t> task_index;
  std::vector<std::vector<double>> d_sr, d_completeness;
  for (const Outcome* o : a) {
    const Outcome* ob = b_slot.at({o->task_id, o->repetition});
    auto [it, added] = task_index.emplace(o->task_id, d_sr.size());
    if (added) {
      d_sr.emplace_back();
      d_completeness.emplace_back();
    }
    d_sr[it->second].push_back(static_cast<double>(o->success) - ob->success);
    d_completeness[it->second].push_back(o->completeness - ob->completeness);
  }
  auto se = [](const std::vector<std::vector<double>>& clusters) {
    absl::StatusOr<scoring::ClusteredMean> m = scoring::ClusteredMeanStandardError(clusters);
    return m.ok() ? Cell::Percent(m->clustered_se) : Cell::Text("n/a");
  };
  t->AddRow({Cell::Text(a_label), Cell::Text(b_label),
             Cell::Percent(cmp->success_rate.mean_difference),
             Cell::Range(cmp->success_rate.interval.lo, cmp->success_rate.interval.hi, 1,
                         scoring::NumberFormat::kPercent),
             se(d_sr), Cell::Percent(cmp->completeness.mean_difference),
             Cell::Range(cmp->completeness.interval.lo, cmp->completeness.interval.hi, 1,
                         scoring::NumberFormat::kPercent),
             se(d_completeness), Cell::Number(cmp->success.p_value, 3),
             Cell::Text(absl::StrCat(cmp->success.a_only, " / ", cmp->success.b_only)),
             Cell::Text(absl::StrCat(a.size(), " / ", task_index.size()))});
}

}  // namespace

absl::StatusOr<std::vector<Table>> PairedTables(const ReportCells& cells) {
  const std::vector<std::string>& methods = cells.methods();
  const int headline_cap = cells.headline_cap();
  std::vector<Table> tables;
  for (const std::string& s : cells.suites()) {
    if (methods.size() < 2) break;
    Table t = PairedTable(
        absl::StrCat("Paired comparison of methods (cap ", headline_cap, ") — ", s),
        absl::StrCat("paired-", Slug(s)));
    for (size_t i = 0; i < methods.size(); ++i) {
      for (size_t j = i + 1; j < methods.size(); ++j) {
        AddPairedRow(cells, &t, cells.MethodLabel(methods[i]), cells.MethodLabel(methods[j]),
                     cells.Headline(methods[i], s), cells.Headline(methods[j], s),
                     absl::StrCat("paired/", s, "/", methods[i], "/", methods[j]));
      }
    }
    if (t.rows.empty()) continue;
    PairedNotes(&t);
    tables.push_back(std::move(t));
  }
  // Evaluator configurations of one method, every pair.
  for (const std::string& m : methods) {
    const auto& configs = cells.configs(m);
    if (configs.size() < 2) continue;
    for (const std::string& s : cells.suites()) {
      Table t = PairedTable(absl::StrCat("Paired comparison of evaluator configurations — ", m,
                                         " (cap ", headline_cap, "), ", s),
                            absl::StrCat("paired-configs-", Slug(m), "-", Slug(s)));
      for (size_t i = 0; i < configs.size(); ++i) {
        for (size_t j = i + 1; j < configs.size(); ++j) {
          AddPairedRow(cells, &t, absl::StrCat("config ", configs[i]),
                       absl::StrCat("config ", configs[j]), cells.Headline(m, s, configs[i]),
                       cells.Headline(m, s, configs[j]),
                       absl::StrCat("paired-configs/", s, "/", m, "/", configs[i], "/",
                                    configs[j]));
        }
      }
      if (t.rows.empty()) continue;
      PairedNotes(&t);
      tables.push_back(std::move(t));
    }
  }
  // Iteration caps of one method (headline configuration): every cap against the headline
  // cap, which is the question "what does stopping earlier cost".
  for (const std::string& m : methods) {
    for (const std::string& s : cells.suites()) {
      const std::set<int> caps = cells.Caps(m, s, cells.headline_config(m));
      if (caps.size() < 2 || !caps.count(headline_cap)) continue;
      Table t = PairedTable(
          absl::StrCat("Paired comparison of iteration caps — ", cells.MethodLabel(m), ", ", s),
          absl::StrCat("paired-caps-", Slug(m), "-", Slug(s)));
      for (int cap : caps) {
        if (cap == headline_cap) continue;
        AddPairedRow(cells, &t, absl::StrCat("cap ", headline_cap), absl::StrCat("cap ", cap),
                     cells.Headline(m, s, "", headline_cap), cells.Headline(m, s, "", cap),
                     absl::StrCat("paired-caps/", s, "/", m, "/", cap));
      }
      if (t.rows.empty()) continue;
      PairedNotes(&t);
      t.notes.push_back("Caps share one run per episode, so cap k is the first k refinements "
                        "of the same loop as the headline cap.");
      tables.push_back(std::move(t));
    }
  }
  return tables;
}

absl::StatusOr<std::vector<Table>> ScoringVariantTables(const ReportCells& cells) {
  std::vector<v1::MethodSpec> resolved;
  for (const v1::MethodSpec& m : cells.spec().methods()) {
    absl::StatusOr<v1::MethodSpec> r = episode::ResolveMethod(m);
    resolved.push_back(r.ok() ? *std::move(r) : m);
  }
  auto reported = [&cells](const std::string& m) {
    return std::find(cells.methods().begin(), cells.methods().end(), m) != cells.methods().end();
  };
  std::vector<Table> tables;
  for (const std::string& s : cells.suites()) {
    Table t = PairedTable(absl::StrCat("Effect of each published-code behaviour on SR and "
                                       "completeness (cap ", cells.headline_cap(), ") — ", s),
                          absl::StrCat("scoring-variants-", Slug(s)));
    std::vector<std::string> overrides;
    for (int i = 0; i < static_cast<int>(resolved.size()); ++i) {
      const int base = ScoringVariantBase(resolved, i);
      if (base < 0) continue;
      const std::string& v = resolved[i].name();
      const std::string& b = resolved[base].name();
      if (!reported(v) || !reported(b)) continue;
      const size_t rows = t.rows.size();
      AddPairedRow(cells, &t, cells.MethodLabel(v), cells.MethodLabel(b), cells.Headline(v, s),
                   cells.Headline(b, s), absl::StrCat("scoring-variants/", s, "/", v, "/", b));
      if (t.rows.size() > rows) {
        overrides.push_back(absl::StrCat(v, ": ", resolved[i].scoring().ShortDebugString()));
      }
    }
    if (t.rows.empty()) continue;
    PairedNotes(&t);
    t.notes.push_back(absl::StrCat(
        "A is B with a scoring override merged over the sweep's scoring (",
        absl::StrJoin(overrides, "; "), "). A draws B's LLM seeds, so Δ is what the override "
        "does to the same tasks and repetitions: the behaviour's effect, the loop's reaction "
        "to the observations it changes included (docs/scoring.md, \"Quirk ablation\")."));
    tables.push_back(std::move(t));
  }
  return tables;
}


}  // namespace uavfarm::coordinator::report_internal
