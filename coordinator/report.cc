#include "coordinator/report.h"

#include <future>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "coordinator/report_caps.h"
#include "coordinator/report_cells.h"
#include "coordinator/report_eval_accuracy.h"
#include "coordinator/report_failures.h"
#include "coordinator/report_figures.h"
#include "coordinator/report_labels.h"
#include "coordinator/report_methods.h"
#include "coordinator/report_paired.h"
#include "coordinator/report_prompts.h"
#include "coordinator/report_replies.h"
#include "scoring/render.h"

namespace uavfarm::coordinator {
namespace {

using report_internal::CapTables;
using report_internal::ConfigurationTables;
using report_internal::EvalAccuracyFigure;
using report_internal::FailureTables;
using report_internal::kSyntheticTableProvenance;
using report_internal::MethodSummaryTable;
using report_internal::Outcome;
using report_internal::OutcomeOf;
using report_internal::PairedTables;
using report_internal::ReportCells;
using report_internal::ReportFigures;
using report_internal::ScoringVariantTables;
using report_internal::TaskSpreadTables;
using report_internal::TruncationCounter;
using scoring::Cell;
using scoring::Table;

// What the report reads out of the results before any table is computed.
struct ReadResults {
  std::vector<Outcome> outcomes;  // Of the episodes that completed.
  std::set<std::string> models;   // The gateway reported.
  LlmUsage usage;
  int64_t truncated_replies = 0;
  Table failed;                   // The episodes that failed on every attempt.
};

// Reads every result (each of one of `episodes`), counting its replies into `truncation`.
absl::StatusOr<ReadResults> Read(const std::vector<v1::EpisodeSpec>& episodes,
                                 const std::vector<v1::EpisodeResult>& results,
                                 TruncationCounter* truncation) {
  std::map<std::string, const v1::EpisodeSpec*> by_id;
  for (const v1::EpisodeSpec& e : episodes) by_id[e.episode_id()] = &e;
  ReadResults read;
  Table& failed = read.failed;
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
        if (!model->empty()) read.models.insert(*model);
      }
    }
    read.usage.Add(r);
    read.truncated_replies += truncation->Add(e, r);
    if (r.status() != v1::EPISODE_DONE) {
      failed.AddRow({Cell::Text(r.episode_id()), Cell::Text(e.suite()), Cell::Text(e.task().id()),
                     Cell::Text(e.method().name()), Cell::Number(e.repetition(), 0),
                     Cell::Text(r.failure_reason())});
      continue;
    }
    for (const v1::CapResult& c : r.caps()) read.outcomes.push_back(OutcomeOf(e, c));
  }
  if (!failed.rows.empty()) {
    failed.notes.push_back(absl::StrCat("n = ", failed.rows.size(), " of ", results.size(),
                                        " episodes. Interval method: none (a list)."));
  }
  return read;
}

// The report's first lines: where the numbers come from, the sweep's totals, its prompts. Reads
// the totals `report` already holds.
std::string Headline(const Report& report, const v1::SweepSpec& spec,
                     const std::string& sweep_id) {
  const std::string models_text =
      report.models.empty() ? "unknown" : absl::StrJoin(report.models, ", ");
  std::string headline =
      report.synthetic
          ? absl::StrCat("SYNTHETIC LLM — these numbers come from the synthetic error model (",
                         models_text,
                         "), a test and planning instrument, not evidence about any language "
                         "model.")
          : absl::StrCat("LLM: ", models_text, ".");
  absl::StrAppend(&headline, "\n\nSweep ", sweep_id, " (", spec.name(), "), seed ", spec.seed(),
                  ": ", report.episodes, " episodes, ", report.failed_episodes,
                  " failed on every attempt; ", report.llm_calls, " LLM calls, ", report.tokens,
                  " tokens, $", absl::StrFormat("%.4f", report.cost_usd), ".");
  if (report.truncated_replies > 0) {
    absl::StrAppend(&headline, " Replies cut off at the token limit: ", report.truncated_replies,
                    " (table truncated-replies).");
  }
  absl::StrAppend(&headline, "\n\n", report.prompts);
  return headline;
}

// Appends the tables and figures computed from the outcomes, in report order. The parts only
// read the outcomes and derive their own seeds, and most of their time is bootstrap
// resampling, so they are computed side by side and assembled in a fixed order: the report is
// the same as computed one part after another.
absl::Status AddSweepParts(const v1::SweepSpec& spec, std::vector<Outcome> outcomes,
                           Report* report) {
  const ReportCells cells(spec, std::move(outcomes), report->synthetic);
  auto summary = std::async(std::launch::async, [&cells] { return MethodSummaryTable(cells); });
  std::vector<std::future<absl::StatusOr<std::vector<Table>>>> parts;
  for (auto part : {&TaskSpreadTables, &FailureTables, &ConfigurationTables, &CapTables,
                    &PairedTables, &ScoringVariantTables}) {
    parts.push_back(std::async(std::launch::async, [&cells, part] { return part(cells); }));
  }
  auto figures = std::async(std::launch::async, [&cells] { return ReportFigures(cells); });
  absl::StatusOr<Table> first = summary.get();
  if (!first.ok()) return first.status();
  report->tables.push_back(*std::move(first));
  for (auto& part : parts) {
    absl::StatusOr<std::vector<Table>> tables = part.get();
    if (!tables.ok()) return tables.status();
    for (Table& t : *tables) report->tables.push_back(std::move(t));
  }
  absl::StatusOr<std::vector<Figure>> drawn = figures.get();
  if (!drawn.ok()) return drawn.status();
  report->figures = *std::move(drawn);
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<Report> BuildReport(const v1::SweepSpec& spec, const std::string& sweep_id,
                                   const std::vector<v1::EpisodeSpec>& episodes,
                                   const std::vector<v1::EpisodeResult>& results,
                                   const ReportExtras& extras) {
  TruncationCounter truncation(episodes);
  absl::StatusOr<ReadResults> read = Read(episodes, results, &truncation);
  if (!read.ok()) return read.status();

  Report report;
  for (const std::string& m : read->models) report.synthetic |= absl::StartsWith(m, "synthetic");
  report.models.assign(read->models.begin(), read->models.end());
  report.episodes = static_cast<int>(results.size());
  report.failed_episodes = static_cast<int>(read->failed.rows.size());
  report.llm_calls = read->usage.calls;
  report.tokens = read->usage.tokens;
  report.cost_usd = read->usage.cost_usd;
  report.truncated_replies = read->truncated_replies;
  PromptsDescription prompts = DescribePrompts(episodes, results);
  report.prompts = prompts.summary;
  report.headline = Headline(report, spec, sweep_id);

  if (!read->outcomes.empty()) {
    if (absl::Status s = AddSweepParts(spec, std::move(read->outcomes), &report); !s.ok()) {
      return s;
    }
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
  if (!read->failed.rows.empty()) report.tables.push_back(std::move(read->failed));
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
