// The report of a finished sweep: the paper's tables computed from its episode results.
//
// BuildReport turns a sweep's episode specs and results into tables through `scoring`:
// SR and completeness per method and suite at the headline cell (Table III), per-task spread
// per method (Table IV), completeness of failed episodes per complexity and failure counts per
// task (Table V and the failure-count figure), SR and completeness per evaluator configuration,
// and SR / completeness / time / price per iteration cap, plus paired comparisons of methods.
// Episodes recorded failed (after every attempt) are excluded from the metrics and counted in a
// table of their own, and so are replies cut off at the token limit (only when there are
// any). A synthetic run says so wherever a reader meets it: the report's first line, every
// table (scoring::Table::provenance: a CSV column, the LaTeX caption, a JSON field), every
// figure (a banner under its title; LLM times are labelled modelled). When the
// evaluation-accuracy experiment's result is given (ReportExtras), its table and figure join.
// Every table's notes state n (tasks x repetitions) and the interval method.
//
// Figures (SVG, scoring/svg.h) come from the same numbers as the tables: SR and completeness vs
// iteration cap with interval bands, LLM time and price per task vs cap, failure counts per task
// by method, mean completeness of failed episodes per method and complexity, and evaluator
// accuracy by configuration.
//
// Deterministic: the same results give byte-identical output (bootstrap seeds derive from the
// sweep seed).
#ifndef UAVFARM_COORDINATOR_REPORT_H_
#define UAVFARM_COORDINATOR_REPORT_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "scoring/table.h"
#include "uavfarm/v1/farm.pb.h"

namespace uavfarm::coordinator {

// One evaluator configuration in the evaluation-accuracy experiment: the evaluator alone on
// observations whose right verdict is known.
struct EvalAccuracyRow {
  std::string config;
  std::string parts;           // "roles+rules", ...
  int correct_items = 0;       // Judgements of correct observations (YES expected) ...
  int correct_accepted = 0;    // ... that said YES.
  int incorrect_items = 0;     // Judgements of incorrect observations (NO expected) ...
  int incorrect_rejected = 0;  // ... that said NO.
  int distinct_items = 0;      // Observations behind them (judgements / repetitions); 0 unknown.
};

struct EvalAccuracyData {
  std::vector<EvalAccuracyRow> configs;
  std::string model;
  std::string source;  // File it was read from, quoted in the table notes.
};

// Reads the JSON that `uavfarm eval-accuracy --format json` prints: its "configurations" array
// (configuration, parts, correct_items, correct_accepted, incorrect_items, incorrect_rejected)
// and, when present, "judgements" (to count distinct items) and "model". InvalidArgument names
// `source` and the offending entry.
absl::StatusOr<EvalAccuracyData> ParseEvalAccuracyJson(const std::string& text,
                                                       const std::string& source);

// Evaluation accuracy on correct O / incorrect O / total per configuration, with Wilson
// intervals over judgements.
absl::StatusOr<scoring::Table> EvalAccuracyTable(const EvalAccuracyData& data);

// The line every figure of a synthetic run shows under its title (scoring's `banner`), so a
// figure copied out of the report still says where its numbers come from.
inline constexpr char kSyntheticFigureBanner[] =
    "SYNTHETIC LLM: made with the synthetic error model, not evidence about any language model";

// An SVG figure of the report; `label` is its file stem.
struct Figure {
  std::string label;
  std::string title;
  std::string svg;
};

// LLM calls (one per generator reply, one per evaluator reply), tokens and cost of one episode.
struct LlmUsage {
  int64_t calls = 0;
  int64_t tokens = 0;
  double cost_usd = 0;
  void Add(const v1::EpisodeResult& result);
};

struct Report {
  bool synthetic = false;               // Some reply came from the synthetic provider.
  std::string headline;                 // First line(s): provenance, n, models.
  std::string prompts;                  // Which prompt packs (report_prompts.h); in the headline.
  std::vector<scoring::Table> tables;   // In report order; labels are file stems.
  std::vector<Figure> figures;          // In report order; labels distinct from the tables'.
  // Totals behind the headline, for the report page.
  std::vector<std::string> models;      // Sorted model names the gateway reported.
  int episodes = 0;                     // Results given.
  int failed_episodes = 0;              // Failed on every attempt.
  int64_t llm_calls = 0;
  int64_t tokens = 0;
  double cost_usd = 0;
  int64_t truncated_replies = 0;        // Generator and evaluator replies cut off at the limit.
};

// Optional inputs that live outside the sweep's journal.
struct ReportExtras {
  const EvalAccuracyData* eval_accuracy = nullptr;
};

absl::StatusOr<Report> BuildReport(const v1::SweepSpec& spec, const std::string& sweep_id,
                                   const std::vector<v1::EpisodeSpec>& episodes,
                                   const std::vector<v1::EpisodeResult>& results,
                                   const ReportExtras& extras = {});

// The whole report in one format: "md", "csv", "json" or "latex".
absl::StatusOr<std::string> RenderReport(const Report& report, const std::string& format);

// Writes tables.{md,json,tex} and one CSV per table into `dir` (created if missing).
absl::Status WriteReportFiles(const Report& report, const std::string& dir);

// Writes `content` to `path` through a temporary file and a rename, so a reader never sees a
// half-written file (base::WriteFileAtomically).
absl::Status WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace uavfarm::coordinator

#endif  // UAVFARM_COORDINATOR_REPORT_H_
