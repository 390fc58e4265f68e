#include "coordinator/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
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
using report_internal::Scores;
using report_internal::ScoringVariantTables;
using report_internal::Slug;
using report_internal::TaskSpreadTables;

class Builder : public report_internal::ReportCells {
 public:
  using ReportCells::ReportCells;

  // Figures, from the same cells and bootstrap seeds as the tables so the two always agree.
  absl::StatusOr<std::vector<Figure>> Figures() const {
    std::vector<Figure> figures;
    for (const std::string& s : suites()) {
      if (absl::Status st = CapFigures(s, &figures); !st.ok()) return st;
    }
    for (const std::string& s : suites()) {
      if (absl::Status st = FailureFigures(s, &figures); !st.ok()) return st;
    }
    return figures;
  }

 private:
  static absl::Status AddFigure(std::vector<Figure>* figures, std::string label,
                                const std::string& title,
                                const absl::StatusOr<std::string>& svg) {
    if (!svg.ok()) {
      return absl::InternalError(absl::StrCat("figure '", label, "': ", svg.status().message()));
    }
    figures->push_back({std::move(label), title, *svg});
    return absl::OkStatus();
  }

  absl::Status CapFigures(const std::string& s, std::vector<Figure>* figures) const {
    scoring::LinePlot sr, completeness, time, price;
    const scoring::Axis cap_axis{"Iteration cap (refinements after the first generation)",
                                 scoring::AxisFormat::kNumber, 0, 0, true};
    sr.x_axis = completeness.x_axis = time.x_axis = price.x_axis = cap_axis;
    sr.y_axis = {"Success rate (%)", scoring::AxisFormat::kPercent, 0, 1};
    completeness.y_axis = {"Completeness (%)", scoring::AxisFormat::kPercent, 0, 1};
    time.y_axis = {synthetic() ? "Modelled LLM time per task (s)" : "LLM time per task (s)"};
    price.y_axis = {"API price per task (USD)"};
    std::string n_text;
    for (const std::string& m : methods()) {
      for (const std::string& c : configs(m)) {
        std::set<int> caps;
        for (const Outcome& o : outcomes()) {
          if (o.method == m && o.config == c && o.suite == s) caps.insert(o.cap);
        }
        if (caps.size() < 2) continue;
        const std::string name =
            configs(m).size() > 1 ? absl::StrCat(m, " (config ", c, ")") : m;
        auto sr_s = Named<scoring::LineSeries>(name), c_s = sr_s, t_s = sr_s, p_s = sr_s;
        for (int cap : caps) {
          auto cell = Headline(m, s, c, cap);
          if (cap == *caps.begin()) {
            absl::StrAppend(&n_text, n_text.empty() ? "" : "; ", name, " ", EpisodeCount(cell));
          }
          absl::StatusOr<scoring::Aggregate> a = scoring::AggregateEpisodes(
              Scores(cell), Options(absl::StrCat("caps/", m, "/", c, "/", s, "/", cap)));
          if (!a.ok()) return a.status();
          std::vector<double> latency, cost;
          for (const Outcome* o : cell) {
            latency.push_back(o->latency_s);
            cost.push_back(o->cost_usd);
          }
          for (scoring::LineSeries* l : {&sr_s, &c_s, &t_s, &p_s}) l->x.push_back(cap);
          sr_s.y.push_back(a->success_rate);
          sr_s.lo.push_back(a->success_wilson.lo);
          sr_s.hi.push_back(a->success_wilson.hi);
          c_s.y.push_back(a->completeness);
          c_s.lo.push_back(a->completeness_bootstrap.lo);
          c_s.hi.push_back(a->completeness_bootstrap.hi);
          for (auto [series, values] : {std::pair{&t_s, &latency}, std::pair{&p_s, &cost}}) {
            series->y.push_back(scoring::Mean(*values));
            absl::StatusOr<scoring::Interval> ti = scoring::TInterval(*values);
            // A time or a price is not negative, whatever a symmetric interval says.
            series->lo.push_back(ti.ok() ? std::max(0.0, ti->lo) : NAN);
            series->hi.push_back(ti.ok() ? ti->hi : NAN);
          }
        }
        sr.series.push_back(std::move(sr_s));
        completeness.series.push_back(std::move(c_s));
        time.series.push_back(std::move(t_s));
        price.series.push_back(std::move(p_s));
      }
    }
    if (sr.series.empty()) return absl::OkStatus();
    const std::string n_note = absl::StrCat("n per point (episodes, tasks × repetitions): ",
                                            n_text, "; caps share runs, so points are paired.");
    sr.title = absl::StrCat("Success rate vs iteration cap — ", s);
    sr.notes = {n_note, "Band: 95% Wilson score interval over episodes."};
    completeness.title = absl::StrCat("Completeness vs iteration cap — ", s);
    completeness.notes = {n_note, absl::StrCat("Band: 95% bootstrap percentile interval, episodes "
                                               "resampled (B = ",
                                               scoring::BootstrapOptions().resamples, ").")};
    time.title = absl::StrCat("LLM time per task vs iteration cap — ", s);
    time.notes = {n_note, "Band: 95% Student t interval of the mean per episode, clipped at 0."};
    price.title = absl::StrCat("API price per task vs iteration cap — ", s);
    price.notes = time.notes;
    if (synthetic()) time.notes.push_back(kModelledLatencyNote);
    for (scoring::LinePlot* plot : {&sr, &completeness, &time, &price}) {
      if (synthetic()) plot->banner = kSyntheticFigureBanner;
    }
    const std::string slug = Slug(s);
    // A run that cost nothing (the synthetic model, a local server without prices) would draw a
    // flat $0 line on a made-up axis: no price figure then.
    bool priced = false;
    for (const scoring::LineSeries& series : price.series) {
      for (double y : series.y) priced |= y > 0;
    }
    for (auto [label, plot] : {std::pair{"sr-vs-cap-", &sr},
                               std::pair{"completeness-vs-cap-", &completeness},
                               std::pair{"time-vs-cap-", &time}, std::pair{"price-vs-cap-", &price}}) {
      if (plot == &price && !priced) continue;
      if (absl::Status st = AddFigure(figures, absl::StrCat(label, slug), plot->title,
                                      scoring::RenderLinePlot(*plot));
          !st.ok()) {
        return st;
      }
    }
    return absl::OkStatus();
  }

  absl::Status FailureFigures(const std::string& s, std::vector<Figure>* figures) const {
    bool labelled = false;
    for (const Outcome& o : outcomes()) labelled |= (o.suite == s && o.complexity != 0);
    if (!labelled) return absl::OkStatus();
    std::vector<std::string> tasks;
    for (const Outcome& o : outcomes()) {
      if (o.suite == s && std::find(tasks.begin(), tasks.end(), o.task_id) == tasks.end())
        tasks.push_back(o.task_id);
    }
    // "advanced/7" -> "7" when every id shares the prefix; the prefix goes to the axis label.
    std::string prefix = tasks.empty() ? "" : tasks[0].substr(0, tasks[0].rfind('/') + 1);
    for (const std::string& t : tasks) {
      if (prefix.empty() || !absl::StartsWith(t, prefix) || t.size() == prefix.size()) prefix.clear();
    }
    scoring::GroupedBars per_task;
    per_task.title = absl::StrCat("Failed repetitions per task by method (cap ", headline_cap(),
                                  ") — ", s);
    for (const std::string& t : tasks) per_task.categories.push_back(t.substr(prefix.size()));
    per_task.x_axis.label = prefix.empty() ? "Task" : absl::StrCat("Task (", prefix, "N)");
    per_task.y_axis = {"Failed repetitions (count)", scoring::AxisFormat::kNumber, 0, 0, true};

    const std::vector<v1::Complexity> levels = {v1::COMPLEXITY_LOW, v1::COMPLEXITY_MEDIUM,
                                                v1::COMPLEXITY_HIGH, v1::COMPLEXITY_VERY_HIGH};
    scoring::GroupedBars failed;
    failed.title = absl::StrCat("Mean completeness of failed episodes per complexity (cap ",
                                headline_cap(), ") — ", s);
    for (v1::Complexity c : levels) failed.categories.push_back(ComplexityLabel(c));
    failed.categories.push_back("Overall");
    failed.x_axis.label = "Task complexity";
    failed.y_axis = {"Completeness of failed episodes (%)", scoring::AxisFormat::kPercent, 0, 1};
    std::vector<std::string> counts;
    int reps = 0;
    for (const std::string& m : methods()) {
      auto cell = Headline(m, s);
      if (cell.empty()) continue;
      counts.push_back(absl::StrCat(m, " ", EpisodeCount(cell)));
      auto bars = Named<scoring::BarSeries>(MethodLabel(m));
      std::map<std::string, int> per_task_reps;
      for (const Outcome* o : cell) reps = std::max(reps, ++per_task_reps[o->task_id]);
      for (const std::string& t : tasks) {
        int failures = 0;
        for (const Outcome* o : cell) failures += (o->task_id == t && !o->success);
        bars.values.push_back(failures);
        bars.n.push_back(per_task_reps[t]);
      }
      per_task.series.push_back(std::move(bars));
      auto level_bars = Named<scoring::BarSeries>(MethodLabel(m));
      auto add_level = [&level_bars](const std::vector<double>& v) {
        level_bars.values.push_back(v.empty() ? NAN : scoring::Mean(v));
        absl::StatusOr<scoring::Interval> ti = scoring::TInterval(v);
        level_bars.lo.push_back(v.size() >= 2 && ti.ok() ? std::max(0.0, ti->lo) : NAN);
        level_bars.hi.push_back(v.size() >= 2 && ti.ok() ? std::min(1.0, ti->hi) : NAN);
        level_bars.n.push_back(static_cast<int>(v.size()));
      };
      std::vector<double> all_failed;
      for (v1::Complexity c : levels) {
        std::vector<double> v;
        for (const Outcome* o : cell) {
          if (o->complexity == c && !o->success) v.push_back(o->completeness);
        }
        add_level(v);
      }
      for (const Outcome* o : cell) {
        if (!o->success) all_failed.push_back(o->completeness);
      }
      add_level(all_failed);
      failed.series.push_back(std::move(level_bars));
    }
    if (per_task.series.empty()) return absl::OkStatus();
    const std::string n_note =
        absl::StrCat("n (episodes, tasks × repetitions): ", absl::StrJoin(counts, "; "), ".");
    per_task.y_axis.max = std::max(1, reps);
    per_task.notes = {n_note, "A failed repetition has completeness < 1; the number under a bar "
                              "(where there is room) is the repetitions of that task. No "
                              "interval (counts)."};
    failed.notes = {n_note, "Each bar: mean over that method's failed episodes of the level, "
                            "their number under it; no bar = no failed episode. Error bars: 95% "
                            "Student t interval of the mean, clipped to [0, 1] (none for one "
                            "episode)."};
    if (synthetic()) per_task.banner = failed.banner = kSyntheticFigureBanner;
    const std::string slug = Slug(s);
    if (absl::Status st = AddFigure(figures, absl::StrCat("failures-per-task-bars-", slug),
                                    per_task.title, scoring::RenderGroupedBars(per_task));
        !st.ok()) {
      return st;
    }
    return AddFigure(figures, absl::StrCat("failed-completeness-bars-", slug), failed.title,
                     scoring::RenderGroupedBars(failed));
  }

};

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
    const Builder b(spec, std::move(outcomes), report.synthetic);
    auto summary = std::async(std::launch::async, [&b] { return MethodSummaryTable(b); });
    std::vector<std::future<absl::StatusOr<std::vector<Table>>>> parts;
    using Part = std::function<absl::StatusOr<std::vector<Table>>()>;
    for (const Part& part : std::vector<Part>{
             [&b] { return TaskSpreadTables(b); }, [&b] { return FailureTables(b); },
             [&b] { return ConfigurationTables(b); }, [&b] { return CapTables(b); },
             [&b] { return PairedTables(b); }, [&b] { return ScoringVariantTables(b); }}) {
      parts.push_back(std::async(std::launch::async, part));
    }
    auto figures = std::async(std::launch::async, [&b] { return b.Figures(); });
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
