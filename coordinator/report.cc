#include "coordinator/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <optional>
#include <set>
#include <tuple>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "coordinator/planner.h"
#include "coordinator/report_cells.h"
#include "coordinator/report_eval_accuracy.h"
#include "coordinator/report_labels.h"
#include "coordinator/report_figures.h"
#include "coordinator/report_failures.h"
#include "coordinator/report_caps.h"
#include "coordinator/report_methods.h"
#include "coordinator/report_paired.h"
#include "coordinator/report_replies.h"
#include "coordinator/report_prompts.h"
#include "nlohmann/json.hpp"
#include "scoring/metrics.h"
#include "scoring/render.h"
#include "scoring/report_tables.h"
#include "scoring/stats.h"
#include "scoring/svg.h"
#include "sim_worker/episode/methods.h"

namespace uavfarm::coordinator {
namespace {

using scoring::Cell;
using scoring::Table;

using report_internal::CapTables;
using report_internal::EvalAccuracyFigure;
using report_internal::ComplexityLabel;
using report_internal::ConfigurationTables;
using report_internal::EpisodeCount;
using report_internal::FailureTables;
using report_internal::kModelledLatencyNote;
using report_internal::kSyntheticTableProvenance;
using report_internal::Named;
using report_internal::MethodSummaryTable;
using report_internal::Outcome;
using report_internal::PairedTables;
using report_internal::ReportCells;
using report_internal::ReportFigures;
using report_internal::Scores;
using report_internal::ScoringVariantTables;
using report_internal::Slug;
using report_internal::TaskSpreadTables;
using report_internal::TruncationCounter;


}  // namespace

absl::StatusOr<Report> BuildReport(const v1::SweepSpec& spec, const std::string& sweep_id,
                                   const std::vector<v1::EpisodeSpec>& episodes,
                                   const std::vector<v1::EpisodeResult>& results,
                                   const ReportExtras& extras) {
  std::map<std::string, const v1::EpisodeSpec*> by_id;
  for (const v1::EpisodeSpec& e : episodes) by_id[e.episode_id()] = &e;
  TruncationCounter truncation(episodes);

  Report report;
  std::vector<Outcome> outcomes;
  std::set<std::string> models;
  LlmUsage usage;
  Table failed;
  failed.title = "Episodes that failed on every attempt (excluded from the metrics)";
  failed.label = "failed-episodes";
  for (const char* h : {"Episode", "Suite", "Task", "Method", "Repetition", "Reason"}) {
    failed.columns.push_back({h, scoring::Align::kLeft});
  }
  for (const v1::EpisodeResult& r : results) {
    auto it = by_id.find(r.episode_id());
    if (it == by_id.end()) {
      return absl::InternalError(absl::StrCat("result for unknown episode ", r.episode_id()));
    }
    const v1::EpisodeSpec& e = *it->second;
    for (const v1::IterationRecord& rec : r.iterations()) {
      for (const std::string* model : {&rec.generator_model(), &rec.evaluator_model()}) {
        if (!model->empty()) models.insert(*model);
      }
    }
    usage.Add(r);
    report.truncated_replies += truncation.Add(e, r);
    if (r.status() != v1::EPISODE_DONE) {
      failed.AddRow({Cell::Text(r.episode_id()), Cell::Text(e.suite()), Cell::Text(e.task().id()),
                     Cell::Text(e.method().name()), Cell::Number(e.repetition(), 0),
                     Cell::Text(r.failure_reason())});
      continue;
    }
    for (const v1::CapResult& c : r.caps()) {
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
      outcomes.push_back(std::move(o));
    }
  }
  for (const std::string& m : models) report.synthetic |= absl::StartsWith(m, "synthetic");
  report.models.assign(models.begin(), models.end());
  report.episodes = static_cast<int>(results.size());
  report.failed_episodes = static_cast<int>(failed.rows.size());
  report.llm_calls = usage.calls;
  report.tokens = usage.tokens;
  report.cost_usd = usage.cost_usd;
  if (!failed.rows.empty()) {
    failed.notes.push_back(absl::StrCat("n = ", failed.rows.size(), " of ", results.size(),
                                        " episodes. Interval method: none (a list)."));
  }

  const std::string models_text = models.empty() ? "unknown" : absl::StrJoin(models, ", ");
  report.headline = report.synthetic
                        ? absl::StrCat("SYNTHETIC LLM — these numbers come from the synthetic "
                                       "error model (", models_text,
                                       "), a test and planning instrument, not evidence about "
                                       "any language model.")
                        : absl::StrCat("LLM: ", models_text, ".");
  absl::StrAppend(&report.headline, "\n\nSweep ", sweep_id, " (", spec.name(), "), seed ",
                  spec.seed(), ": ", results.size(), " episodes, ", failed.rows.size(),
                  " failed on every attempt; ", usage.calls, " LLM calls, ", usage.tokens,
                  " tokens, $", absl::StrFormat("%.4f", usage.cost_usd), ".");
  if (report.truncated_replies > 0) {
    absl::StrAppend(&report.headline, " Replies cut off at the token limit: ",
                    report.truncated_replies, " (table truncated-replies).");
  }
  PromptsDescription prompts = DescribePrompts(episodes, results);
  report.prompts = prompts.summary;
  absl::StrAppend(&report.headline, "\n\n", prompts.summary);

  if (!outcomes.empty()) {
    // The parts only read the outcomes and derive their own seeds, and most of their time is
    // bootstrap resampling, so they are computed side by side and assembled in a fixed order:
    // the report is the same as computed one part after another.
    const ReportCells cells(spec, std::move(outcomes), report.synthetic);
    auto summary =
        std::async(std::launch::async, [&cells] { return MethodSummaryTable(cells); });
    std::vector<std::future<absl::StatusOr<std::vector<Table>>>> parts;
    for (auto part : {&TaskSpreadTables, &FailureTables, &ConfigurationTables, &CapTables,
                      &PairedTables, &ScoringVariantTables}) {
      parts.push_back(std::async(std::launch::async, [&cells, part] { return part(cells); }));
    }
    auto figures = std::async(std::launch::async, [&cells] { return ReportFigures(cells); });
    absl::StatusOr<Table> first = summary.get();
    if (!first.ok()) return first.status();
    report.tables.push_back(*std::move(first));
    for (auto& part : parts) {
      absl::StatusOr<std::vector<Table>> tables = part.get();
      if (!tables.ok()) return tables.status();
      for (Table& t : *tables) report.tables.push_back(std::move(t));
    }
    absl::StatusOr<std::vector<Figure>> drawn = figures.get();
    if (!drawn.ok()) return drawn.status();
    report.figures = *std::move(drawn);
  }
  if (extras.eval_accuracy != nullptr) {
    absl::StatusOr<Table> t = EvalAccuracyTable(*extras.eval_accuracy);
    if (!t.ok()) return t.status();
    report.tables.push_back(*std::move(t));
    absl::StatusOr<Figure> f = EvalAccuracyFigure(*extras.eval_accuracy, report.synthetic);
    if (!f.ok()) return f.status();
    report.figures.push_back(*std::move(f));
  }
  if (prompts.table) report.tables.push_back(*std::move(prompts.table));
  if (std::optional<Table> t = truncation.Table()) report.tables.push_back(*std::move(t));
  if (!failed.rows.empty()) report.tables.push_back(std::move(failed));
  if (report.synthetic) {
    for (Table& t : report.tables) t.provenance = kSyntheticTableProvenance;
  }
  for (const Table& t : report.tables) {
    if (absl::Status s = scoring::ValidateTable(t); !s.ok()) {
      return absl::InternalError(absl::StrCat("table '", t.label, "': ", s.message()));
    }
  }
  return report;
}

}  // namespace uavfarm::coordinator
