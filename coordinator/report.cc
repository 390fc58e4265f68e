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
#include "coordinator/report_labels.h"
#include "coordinator/report_figures.h"
#include "coordinator/report_failures.h"
#include "coordinator/report_caps.h"
#include "coordinator/report_methods.h"
#include "coordinator/report_paired.h"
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


absl::StatusOr<scoring::Interval> Wilson(int k, int n) {
  if (n == 0) return scoring::Interval{NAN, NAN};
  return scoring::WilsonInterval(k, n);
}

std::string EvalNote(const EvalAccuracyData& data) {
  std::vector<std::string> n;
  for (const EvalAccuracyRow& r : data.configs) {
    n.push_back(absl::StrCat(r.config, ": ", r.correct_items + r.incorrect_items, " judgements",
                             r.distinct_items > 0 ? absl::StrCat(" of ", r.distinct_items,
                                                                 " observations")
                                                  : ""));
  }
  return absl::StrCat("n: ", absl::StrJoin(n, "; "), ".");
}

// Whether the evaluation-accuracy experiment's verdicts came from the synthetic provider (its
// model names all start so).
bool SyntheticEvaluator(const EvalAccuracyData& data) {
  return absl::StartsWith(data.model, "synthetic");
}

absl::StatusOr<Figure> EvalAccuracyFigure(const EvalAccuracyData& data, bool synthetic) {
  scoring::GroupedBars chart;
  chart.title = "Evaluator accuracy by configuration";
  if (synthetic || SyntheticEvaluator(data)) chart.banner = kSyntheticFigureBanner;
  chart.x_axis.label = "Evaluator prompt configuration";
  chart.y_axis = {"Accuracy (%)", scoring::AxisFormat::kPercent, 0, 1};
  auto on_correct = Named<scoring::BarSeries>("on correct O (YES expected)");
  auto on_incorrect = Named<scoring::BarSeries>("on incorrect O (NO expected)");
  auto total = Named<scoring::BarSeries>("total");
  for (const EvalAccuracyRow& r : data.configs) {
    chart.categories.push_back(r.parts.empty() || r.parts == r.config
                                   ? r.config
                                   : absl::StrCat(r.config, " (", r.parts, ")"));
    for (auto [series, k, n] :
         {std::tuple{&on_correct, r.correct_accepted, r.correct_items},
          std::tuple{&on_incorrect, r.incorrect_rejected, r.incorrect_items},
          std::tuple{&total, r.correct_accepted + r.incorrect_rejected,
                     r.correct_items + r.incorrect_items}}) {
      absl::StatusOr<scoring::Interval> w = Wilson(k, n);
      if (!w.ok()) return w.status();
      series->values.push_back(n ? static_cast<double>(k) / n : NAN);
      series->lo.push_back(w->lo);
      series->hi.push_back(w->hi);
      series->n.push_back(n);
    }
  }
  chart.series = {on_correct, on_incorrect, total};
  chart.notes = {EvalNote(data),
                 "Error bars: 95% Wilson score interval over judgements (repetitions of one "
                 "observation are not independent, so they are narrower than they should be); "
                 "the number under a bar: judgements."};
  absl::StatusOr<std::string> svg = scoring::RenderGroupedBars(chart);
  if (!svg.ok()) return svg.status();
  return Figure{"eval-accuracy-bars", chart.title, *svg};
}

}  // namespace

absl::StatusOr<EvalAccuracyData> ParseEvalAccuracyJson(const std::string& text,
                                                       const std::string& source) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    return absl::InvalidArgumentError(absl::StrCat(source, ": not a JSON object"));
  }
  if (!j.contains("configurations") || !j["configurations"].is_array() ||
      j["configurations"].empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(source, ": needs a non-empty \"configurations\" array"));
  }
  EvalAccuracyData data;
  data.source = source;
  if (j.contains("model") && j["model"].is_string()) data.model = j["model"].get<std::string>();
  std::map<std::string, std::set<std::string>> items_per_config;
  if (j.contains("judgements") && j["judgements"].is_array()) {
    for (const auto& e : j["judgements"]) {
      if (e.is_object() && e.contains("configuration") && e["configuration"].is_string() &&
          e.contains("item") && e["item"].is_string()) {
        items_per_config[e["configuration"].get<std::string>()].insert(e["item"].get<std::string>());
      }
    }
  }
  size_t index = 0;
  for (const auto& c : j["configurations"]) {
    const std::string where = absl::StrCat(source, ": configurations[", index++, "]");
    if (!c.is_object() || !c.contains("configuration") || !c["configuration"].is_string()) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": needs a \"configuration\" name"));
    }
    EvalAccuracyRow row;
    row.config = c["configuration"].get<std::string>();
    if (c.contains("parts") && c["parts"].is_string()) row.parts = c["parts"].get<std::string>();
    for (auto [key, field] : {std::pair{"correct_items", &row.correct_items},
                              std::pair{"correct_accepted", &row.correct_accepted},
                              std::pair{"incorrect_items", &row.incorrect_items},
                              std::pair{"incorrect_rejected", &row.incorrect_rejected}}) {
      if (!c.contains(key) || !c[key].is_number_integer() || c[key].get<int64_t>() < 0) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, " (", row.config, "): \"", key, "\" must be a count >= 0"));
      }
      *field = c[key].get<int>();
    }
    if (row.correct_accepted > row.correct_items || row.incorrect_rejected > row.incorrect_items) {
      return absl::InvalidArgumentError(absl::StrCat(
          where, " (", row.config, "): more right verdicts than judgements"));
    }
    if (row.correct_items + row.incorrect_items == 0) {
      return absl::InvalidArgumentError(absl::StrCat(where, " (", row.config, "): no judgements"));
    }
    auto it = items_per_config.find(row.config);
    if (it != items_per_config.end()) row.distinct_items = static_cast<int>(it->second.size());
    data.configs.push_back(std::move(row));
  }
  return data;
}

absl::StatusOr<Table> EvalAccuracyTable(const EvalAccuracyData& data) {
  Table t;
  t.title = "Evaluation accuracy per evaluator configuration";
  t.label = "eval-accuracy";
  if (SyntheticEvaluator(data)) t.provenance = kSyntheticTableProvenance;
  t.groups = {{"", 2}, {"On correct O", 3}, {"On incorrect O", 3}, {"Total", 3}};
  t.columns = {{"Configuration", scoring::Align::kLeft}, {"Parts", scoring::Align::kLeft}};
  for (int g = 0; g < 3; ++g) {
    t.columns.push_back({"Accuracy"});
    t.columns.push_back({"95% Wilson"});
    t.columns.push_back({"n"});
  }
  for (const EvalAccuracyRow& r : data.configs) {
    scoring::Row& row = t.AddRow({Cell::Text(r.config), Cell::Text(r.parts)});
    for (auto [k, n] : {std::pair{r.correct_accepted, r.correct_items},
                        std::pair{r.incorrect_rejected, r.incorrect_items},
                        std::pair{r.correct_accepted + r.incorrect_rejected,
                                  r.correct_items + r.incorrect_items}}) {
      if (n == 0) {
        row.cells.insert(row.cells.end(), {Cell::Text("—"), Cell::Empty(), Cell::Number(0, 0)});
        continue;
      }
      absl::StatusOr<scoring::Interval> w = Wilson(k, n);
      if (!w.ok()) return w.status();
      row.cells.push_back(Cell::Percent(static_cast<double>(k) / n));
      row.cells.push_back(Cell::Range(w->lo, w->hi, 1, scoring::NumberFormat::kPercent));
      row.cells.push_back(Cell::Number(n, 0));
    }
  }
  t.notes.push_back(EvalNote(data));
  t.notes.push_back("Interval method: 95% Wilson score over judgements; repetitions of one "
                    "observation are not independent, so the intervals are optimistic.");
  if (!data.source.empty() || !data.model.empty()) {
    t.notes.push_back(absl::StrCat("From ", data.source.empty() ? "the eval-accuracy run" : data.source,
                                   data.model.empty() ? "" : absl::StrCat(", evaluator model ", data.model),
                                   "."));
  }
  if (absl::Status s = scoring::ValidateTable(t); !s.ok()) return s;
  return t;
}

// Whether the iteration asked the evaluator: a reasoning model that spent its budget thinking
// answers with no text, but with a finish reason.
bool Evaluated(const v1::IterationRecord& it) {
  return !it.evaluator_reply().empty() || !it.evaluator_finish_reason().empty();
}

// Replies cut off at the token limit in one cell (suite, method, evaluator configuration),
// over every iteration of every episode.
struct TruncationCount {
  std::string suite, method, config;
  int64_t generator = 0, generator_truncated = 0;
  int64_t evaluator = 0, evaluator_truncated = 0;
  int episodes = 0, episodes_truncated = 0;
};

// The truncated-replies table, one row per cell in plan order; nullopt when no reply was cut
// off, so a sweep without truncation (every synthetic sweep without max_tokens) is unchanged.
std::optional<Table> TruncationTable(const std::vector<TruncationCount>& cells) {
  int64_t generator = 0, evaluator = 0, truncated = 0;
  int episodes = 0, affected = 0;
  for (const TruncationCount& c : cells) {
    generator += c.generator;
    evaluator += c.evaluator;
    truncated += c.generator_truncated + c.evaluator_truncated;
    episodes += c.episodes;
    affected += c.episodes_truncated;
  }
  if (truncated == 0) return std::nullopt;
  Table t;
  t.title = "Replies cut off at the token limit (finish reason \"length\")";
  t.label = "truncated-replies";
  t.groups = {{"", 3}, {"Generator", 2}, {"Evaluator", 2}, {"", 2}};
  for (const char* h : {"Suite", "Method", "Configuration"}) {
    t.columns.push_back({h, scoring::Align::kLeft});
  }
  for (const char* h : {"Replies", "Truncated", "Replies", "Truncated", "Episodes",
                        "Episodes with a truncated reply"}) {
    t.columns.push_back({h});
  }
  for (const TruncationCount& c : cells) {
    if (c.episodes == 0) continue;
    t.AddRow({Cell::Text(c.suite), Cell::Text(c.method), Cell::Text(c.config),
              Cell::Number(static_cast<double>(c.generator), 0),
              Cell::Number(static_cast<double>(c.generator_truncated), 0),
              Cell::Number(static_cast<double>(c.evaluator), 0),
              Cell::Number(static_cast<double>(c.evaluator_truncated), 0),
              Cell::Number(c.episodes, 0), Cell::Number(c.episodes_truncated, 0)});
  }
  t.notes.push_back(
      "A reply is truncated when the provider's finish reason is \"length\": it stopped at "
      "max_tokens, or a reasoning model spent the budget thinking. It is scored like any other "
      "reply (the code or the verdict is read from what arrived); the iteration records mark it "
      "(generator_truncated, evaluator_truncated). Self-evaluating methods count their "
      "self-evaluations as evaluator replies.");
  t.notes.push_back(absl::StrCat(
      "n = ", generator + evaluator, " replies (", generator, " generator, ", evaluator,
      " evaluator) in ", episodes, " episodes, every iteration of every episode including failed "
      "ones; ", truncated, " truncated, in ", affected, " episodes."));
  t.notes.push_back("Interval method: none (counts).");
  return t;
}

void LlmUsage::Add(const v1::EpisodeResult& result) {
  for (const v1::IterationRecord& it : result.iterations()) {
    calls += 1 + (Evaluated(it) ? 1 : 0);
    tokens += it.generator_usage().prompt_tokens() + it.generator_usage().completion_tokens() +
              it.evaluator_usage().prompt_tokens() + it.evaluator_usage().completion_tokens();
    cost_usd += it.cost_usd();
  }
}

absl::StatusOr<Report> BuildReport(const v1::SweepSpec& spec, const std::string& sweep_id,
                                   const std::vector<v1::EpisodeSpec>& episodes,
                                   const std::vector<v1::EpisodeResult>& results,
                                   const ReportExtras& extras) {
  std::map<std::string, const v1::EpisodeSpec*> by_id;
  for (const v1::EpisodeSpec& e : episodes) by_id[e.episode_id()] = &e;
  // Truncation cells in plan order, so the table does not depend on the order results landed.
  std::vector<TruncationCount> truncation;
  std::map<std::tuple<std::string, std::string, std::string>, size_t> truncation_cell;
  for (const v1::EpisodeSpec& e : episodes) {
    auto key = std::make_tuple(e.suite(), e.method().name(), e.evaluator_config().name());
    if (truncation_cell.emplace(key, truncation.size()).second) {
      truncation.push_back({e.suite(), e.method().name(), e.evaluator_config().name()});
    }
  }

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
    TruncationCount& cut = truncation[truncation_cell.at(
        std::make_tuple(e.suite(), e.method().name(), e.evaluator_config().name()))];
    ++cut.episodes;
    int64_t episode_cut = 0;
    for (const v1::IterationRecord& rec : r.iterations()) {
      ++cut.generator;
      cut.evaluator += Evaluated(rec) ? 1 : 0;
      cut.generator_truncated += rec.generator_truncated() ? 1 : 0;
      cut.evaluator_truncated += rec.evaluator_truncated() ? 1 : 0;
      episode_cut += (rec.generator_truncated() ? 1 : 0) + (rec.evaluator_truncated() ? 1 : 0);
    }
    cut.episodes_truncated += episode_cut > 0 ? 1 : 0;
    report.truncated_replies += episode_cut;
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
  if (std::optional<Table> t = TruncationTable(truncation)) report.tables.push_back(*std::move(t));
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

absl::StatusOr<std::string> RenderReport(const Report& report, const std::string& format) {
  absl::StatusOr<scoring::TableFormat> f = scoring::ParseTableFormat(format);
  if (!f.ok()) return f.status();
  if (format == "json") {
    nlohmann::ordered_json doc;
    doc["synthetic"] = report.synthetic;
    doc["headline"] = report.headline;
    doc["tables"] = nlohmann::ordered_json::array();
    for (const Table& t : report.tables) {
      absl::StatusOr<std::string> one = scoring::RenderJson(t);
      if (!one.ok()) return one.status();
      doc["tables"].push_back(nlohmann::ordered_json::parse(*one));
    }
    return doc.dump(2) + "\n";
  }
  std::string out;
  const bool md = format == "md";
  const bool latex = format == "latex";
  const std::string comment = latex ? "% " : (md ? "" : "# ");
  for (absl::string_view line : absl::StrSplit(report.headline, '\n')) {
    absl::StrAppend(&out, comment, line, "\n");
  }
  absl::StrAppend(&out, "\n");
  for (const Table& t : report.tables) {
    absl::StatusOr<std::string> one = scoring::RenderTable(t, *f);
    if (!one.ok()) return one.status();
    absl::StrAppend(&out, *one, "\n");
  }
  return out;
}

absl::Status WriteFileAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << content;
    if (!out) return absl::DataLossError(absl::StrCat(tmp, ": write failed"));
  }
  std::error_code rename_ec;
  std::filesystem::rename(tmp, path, rename_ec);
  if (rename_ec) return absl::DataLossError(absl::StrCat(path, ": ", rename_ec.message()));
  return absl::OkStatus();
}

absl::Status WriteReportFiles(const Report& report, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return absl::PermissionDeniedError(absl::StrCat(dir, ": ", ec.message()));
  const auto write = &WriteFileAtomically;
  for (const auto& [format, name] : std::vector<std::pair<std::string, std::string>>{
           {"md", "tables.md"}, {"json", "tables.json"}, {"latex", "tables.tex"}}) {
    absl::StatusOr<std::string> text = RenderReport(report, format);
    if (!text.ok()) return text.status();
    if (absl::Status s = write(absl::StrCat(dir, "/", name), *text); !s.ok()) return s;
  }
  for (const Table& t : report.tables) {
    absl::StatusOr<std::string> csv = scoring::RenderCsv(t);
    if (!csv.ok()) return csv.status();
    if (absl::Status s = write(absl::StrCat(dir, "/", t.label, ".csv"), *csv); !s.ok()) return s;
  }
  return absl::OkStatus();
}

}  // namespace uavfarm::coordinator
