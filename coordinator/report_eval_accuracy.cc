#include "coordinator/report_eval_accuracy.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "coordinator/report_cells.h"
#include "coordinator/report_labels.h"
#include "nlohmann/json.hpp"
#include "scoring/render.h"
#include "scoring/stats.h"
#include "scoring/svg.h"

namespace uavfarm::coordinator {
namespace {

using report_internal::kSyntheticTableProvenance;
using report_internal::Named;
using scoring::Cell;
using scoring::Table;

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

}  // namespace

namespace report_internal {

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

}  // namespace report_internal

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

}  // namespace uavfarm::coordinator
