#include "coordinator/report_figures.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "coordinator/report_labels.h"
#include "scoring/stats.h"
#include "scoring/svg.h"

namespace uavfarm::coordinator::report_internal {

namespace {

absl::Status AddFigure(std::vector<Figure>* figures, std::string label, const std::string& title,
                       const absl::StatusOr<std::string>& svg) {
  if (!svg.ok()) {
    return absl::InternalError(absl::StrCat("figure '", label, "': ", svg.status().message()));
  }
  figures->push_back({std::move(label), title, *svg});
  return absl::OkStatus();
}

absl::Status CapFigures(const ReportCells& cells, const std::string& s,
                        std::vector<Figure>* figures) {
  scoring::LinePlot sr, completeness, time, price;
  const scoring::Axis cap_axis{"Iteration cap (refinements after the first generation)",
                               scoring::AxisFormat::kNumber, 0, 0, true};
  sr.x_axis = completeness.x_axis = time.x_axis = price.x_axis = cap_axis;
  sr.y_axis = {"Success rate (%)", scoring::AxisFormat::kPercent, 0, 1};
  completeness.y_axis = {"Completeness (%)", scoring::AxisFormat::kPercent, 0, 1};
  time.y_axis = {cells.synthetic() ? "Modelled LLM time per task (s)" : "LLM time per task (s)"};
  price.y_axis = {"API price per task (USD)"};
  std::string n_text;
  for (const std::string& m : cells.methods()) {
    for (const std::string& c : cells.configs(m)) {
      const std::set<int> caps = cells.Caps(m, s, c);
      if (caps.size() < 2) continue;
      const std::string name =
          cells.configs(m).size() > 1 ? absl::StrCat(m, " (config ", c, ")") : m;
      auto sr_s = Named<scoring::LineSeries>(name), c_s = sr_s, t_s = sr_s, p_s = sr_s;
      for (int cap : caps) {
        auto cell = cells.Headline(m, s, c, cap);
        if (cap == *caps.begin()) {
          absl::StrAppend(&n_text, n_text.empty() ? "" : "; ", name, " ", EpisodeCount(cell));
        }
        absl::StatusOr<scoring::Aggregate> a = scoring::AggregateEpisodes(
            Scores(cell), cells.Options(absl::StrCat("caps/", m, "/", c, "/", s, "/", cap)));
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
  if (cells.synthetic()) time.notes.push_back(kModelledLatencyNote);
  for (scoring::LinePlot* plot : {&sr, &completeness, &time, &price}) {
    if (cells.synthetic()) plot->banner = kSyntheticFigureBanner;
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
                             std::pair{"time-vs-cap-", &time},
                             std::pair{"price-vs-cap-", &price}}) {
    if (plot == &price && !priced) continue;
    if (absl::Status st = AddFigure(figures, absl::StrCat(label, slug), plot->title,
                                    scoring::RenderLinePlot(*plot));
        !st.ok()) {
      return st;
    }
  }
  return absl::OkStatus();
}

absl::Status FailureFigures(const ReportCells& cells, const std::string& s,
                            std::vector<Figure>* figures) {
  if (!cells.HasComplexity(s)) return absl::OkStatus();
  const std::vector<std::string> tasks = cells.Tasks(s);
  // "advanced/7" -> "7" when every id shares the prefix; the prefix goes to the axis label.
  std::string prefix = tasks.empty() ? "" : tasks[0].substr(0, tasks[0].rfind('/') + 1);
  for (const std::string& t : tasks) {
    if (prefix.empty() || !absl::StartsWith(t, prefix) || t.size() == prefix.size()) prefix.clear();
  }
  scoring::GroupedBars per_task;
  per_task.title = absl::StrCat("Failed repetitions per task by method (cap ",
                                cells.headline_cap(), ") — ", s);
  for (const std::string& t : tasks) per_task.categories.push_back(t.substr(prefix.size()));
  per_task.x_axis.label = prefix.empty() ? "Task" : absl::StrCat("Task (", prefix, "N)");
  per_task.y_axis = {"Failed repetitions (count)", scoring::AxisFormat::kNumber, 0, 0, true};

  scoring::GroupedBars failed;
  failed.title = absl::StrCat("Mean completeness of failed episodes per complexity (cap ",
                              cells.headline_cap(), ") — ", s);
  for (v1::Complexity c : kComplexityLevels) failed.categories.push_back(ComplexityLabel(c));
  failed.categories.push_back("Overall");
  failed.x_axis.label = "Task complexity";
  failed.y_axis = {"Completeness of failed episodes (%)", scoring::AxisFormat::kPercent, 0, 1};
  std::vector<std::string> counts;
  int reps = 0;
  for (const std::string& m : cells.methods()) {
    auto cell = cells.Headline(m, s);
    if (cell.empty()) continue;
    counts.push_back(absl::StrCat(m, " ", EpisodeCount(cell)));
    auto bars = Named<scoring::BarSeries>(cells.MethodLabel(m));
    std::map<std::string, int> per_task_reps;
    for (const Outcome* o : cell) reps = std::max(reps, ++per_task_reps[o->task_id]);
    for (const std::string& t : tasks) {
      int failures = 0;
      for (const Outcome* o : cell) failures += (o->task_id == t && !o->success);
      bars.values.push_back(failures);
      bars.n.push_back(per_task_reps[t]);
    }
    per_task.series.push_back(std::move(bars));
    auto level_bars = Named<scoring::BarSeries>(cells.MethodLabel(m));
    auto add_level = [&level_bars](const std::vector<double>& v) {
      level_bars.values.push_back(v.empty() ? NAN : scoring::Mean(v));
      absl::StatusOr<scoring::Interval> ti = scoring::TInterval(v);
      level_bars.lo.push_back(v.size() >= 2 && ti.ok() ? std::max(0.0, ti->lo) : NAN);
      level_bars.hi.push_back(v.size() >= 2 && ti.ok() ? std::min(1.0, ti->hi) : NAN);
      level_bars.n.push_back(static_cast<int>(v.size()));
    };
    std::vector<double> all_failed;
    for (v1::Complexity c : kComplexityLevels) {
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
  if (cells.synthetic()) per_task.banner = failed.banner = kSyntheticFigureBanner;
  const std::string slug = Slug(s);
  if (absl::Status st = AddFigure(figures, absl::StrCat("failures-per-task-bars-", slug),
                                  per_task.title, scoring::RenderGroupedBars(per_task));
      !st.ok()) {
    return st;
  }
  return AddFigure(figures, absl::StrCat("failed-completeness-bars-", slug), failed.title,
                   scoring::RenderGroupedBars(failed));
}

}  // namespace

absl::StatusOr<std::vector<Figure>> ReportFigures(const ReportCells& cells) {
  std::vector<Figure> figures;
  for (const std::string& s : cells.suites()) {
    if (absl::Status st = CapFigures(cells, s, &figures); !st.ok()) return st;
  }
  for (const std::string& s : cells.suites()) {
    if (absl::Status st = FailureFigures(cells, s, &figures); !st.ok()) return st;
  }
  return figures;
}

}  // namespace uavfarm::coordinator::report_internal
