#include "scoring/svg.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "base/angles.h"

namespace uavfarm {
namespace scoring {
namespace {

constexpr char kFont[] = "DejaVu Sans, Helvetica, Arial, sans-serif";
// Okabe & Ito (2008), "Color Universal Design": distinguishable under the common colour-vision
// deficiencies. Vermillion is kept apart for highlighting mismatches in flight-path plots.
constexpr const char* kPalette[] = {"#0072B2", "#E69F00", "#009E73", "#CC79A7",
                                    "#56B4E9", "#D55E00", "#000000", "#F0E442"};
constexpr const char* kPathPalette[] = {"#0072B2", "#009E73", "#E69F00", "#CC79A7", "#56B4E9"};
constexpr char kMismatch[] = "#D55E00";
constexpr char kReference[] = "#555555";
// Dash patterns per series so lines stay apart in greyscale print, too.
constexpr const char* kDashes[] = {"", "7 4", "2 3", "9 3 2 3"};

constexpr double kTitleSize = 16, kLabelSize = 14, kTickSize = 12, kNoteSize = 12;
constexpr double kBannerSize = 13, kCountSize = 10;
// Vertical room the banner line takes under the title.
constexpr double kBannerRoom = 22;

const char* Colour(size_t i) { return kPalette[i % (sizeof(kPalette) / sizeof(kPalette[0]))]; }
const char* PathColour(size_t i) {
  return kPathPalette[i % (sizeof(kPathPalette) / sizeof(kPathPalette[0]))];
}
const char* Dash(size_t i) { return kDashes[i % (sizeof(kDashes) / sizeof(kDashes[0]))]; }

// Coordinates with two decimals and no trailing zeros: stable text for the same input.
std::string Num(double v) {
  if (std::fabs(v) < 0.005) return "0";
  std::string s = absl::StrFormat("%.2f", v);
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s;
}

// Approximate rendered width of text in a sans-serif font: a layout estimate, not a metric.
double TextWidth(absl::string_view text, double size) {
  int glyphs = 0;
  for (unsigned char c : text) glyphs += (c & 0xC0) != 0x80;
  return glyphs * size * 0.58;
}

// Decimals that tell apart consecutive ticks `step` apart.
int DecimalsFor(double step) {
  if (!(step > 0)) return 0;
  int d = 0;
  double s = step;
  while (d < 6 && std::fabs(s - std::round(s)) > 1e-9 * std::max(1.0, std::fabs(s))) {
    s *= 10;
    ++d;
  }
  return d;
}

std::string TickLabel(double v, const Axis& axis, double step) {
  if (axis.format == AxisFormat::kPercent) {
    return absl::StrFormat("%.*f%%", DecimalsFor(step * 100), v * 100 + 0.0);
  }
  const double shown = std::fabs(v) < step * 1e-9 ? 0.0 : v;
  return absl::StrFormat("%.*f", DecimalsFor(step), shown);
}

std::string ValueText(double v, AxisFormat format) {
  if (!std::isfinite(v)) return "n/a";
  if (format == AxisFormat::kPercent) return absl::StrFormat("%.1f%%", v * 100);
  if (std::fabs(v - std::round(v)) < 1e-9) return absl::StrFormat("%.0f", v + 0.0);
  return absl::StrFormat("%.4g", v);
}

// A linear map from data to pixels.
struct Scale {
  double d0 = 0, d1 = 1, p0 = 0, p1 = 1;
  double operator()(double v) const { return p0 + (v - d0) / (d1 - d0) * (p1 - p0); }
};

void Text(std::string* out, double x, double y, absl::string_view text, double size,
          absl::string_view anchor = "start", absl::string_view extra = "") {
  absl::StrAppend(out, "<text x=\"", Num(x), "\" y=\"", Num(y), "\" font-size=\"", Num(size),
                  "\"", anchor == "start" ? "" : absl::StrCat(" text-anchor=\"", anchor, "\""),
                  extra.empty() ? "" : " ", extra, ">", EscapeXml(text), "</text>\n");
}

std::string Header(double width, double height, absl::string_view title) {
  return absl::StrCat(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"",
      Num(width), "\" height=\"", Num(height), "\" viewBox=\"0 0 ", Num(width), " ", Num(height),
      "\" font-family=\"", kFont, "\">\n<title>", EscapeXml(title), "</title>\n",
      "<rect x=\"0\" y=\"0\" width=\"", Num(width), "\" height=\"", Num(height),
      "\" fill=\"#ffffff\"/>\n");
}

std::vector<std::string> Wrap(absl::string_view text, size_t max_glyphs);

// Notes as lines that fit a canvas `width` wide (they wrap rather than widen the figure).
std::vector<std::string> WrapNotes(const std::vector<std::string>& notes, double width) {
  std::vector<std::string> lines;
  const size_t glyphs = static_cast<size_t>((width - 32) / (kNoteSize * 0.58));
  for (const std::string& note : notes) {
    for (std::string& line : Wrap(note, glyphs)) lines.push_back(std::move(line));
  }
  return lines;
}

// The banner under the title at `left` (bold vermillion); nothing when it is empty.
void Banner(std::string* out, double left, absl::string_view banner) {
  if (banner.empty()) return;
  Text(out, left, 50, banner, kBannerSize, "start",
       absl::StrCat("font-weight=\"bold\" fill=\"", kMismatch, "\" class=\"banner\""));
}

void Notes(std::string* out, const std::vector<std::string>& notes, double y) {
  for (const std::string& note : notes) {
    Text(out, 16, y, note, kNoteSize, "start", "fill=\"#333333\"");
    y += 18;
  }
}

// The data range of an axis: the fixed one, or the ticks around [lo, hi].
struct Range {
  double lo = 0, hi = 1;
  std::vector<double> ticks;
};

Range FitRange(const Axis& axis, double lo, double hi, int target) {
  Range r;
  if (axis.min < axis.max) {
    r.lo = axis.min;
    r.hi = axis.max;
    for (double t : NiceTicks(r.lo, r.hi, target, axis.integer_ticks)) {
      if (t >= r.lo - 1e-9 && t <= r.hi + 1e-9) r.ticks.push_back(t);
    }
    return r;
  }
  if (!(lo <= hi)) lo = 0, hi = 1;  // No finite data.
  r.ticks = NiceTicks(lo, hi, target, axis.integer_ticks);
  r.lo = r.ticks.front();
  r.hi = r.ticks.back();
  return r;
}

double TickStep(const std::vector<double>& ticks) {
  return ticks.size() >= 2 ? ticks[1] - ticks[0] : 1;
}

// Grid, ticks and axis labels for a plot area; returns nothing, appends to out.
void Frame(std::string* out, double left, double top, double width, double height,
           const Axis& x_axis, const Range& xr, const Scale& xs, const Axis& y_axis,
           const Range& yr, const Scale& ys, bool x_ticks = true) {
  absl::StrAppend(out, "<g class=\"axes\" stroke-linecap=\"square\">\n");
  const double x_step = TickStep(xr.ticks), y_step = TickStep(yr.ticks);
  for (double t : yr.ticks) {
    const double y = ys(t);
    absl::StrAppend(out, "<line x1=\"", Num(left), "\" y1=\"", Num(y), "\" x2=\"",
                    Num(left + width), "\" y2=\"", Num(y), "\" stroke=\"#dddddd\"/>\n");
    Text(out, left - 8, y + 4, TickLabel(t, y_axis, y_step), kTickSize, "end");
  }
  if (x_ticks) {
    for (double t : xr.ticks) {
      const double x = xs(t);
      absl::StrAppend(out, "<line x1=\"", Num(x), "\" y1=\"", Num(top + height), "\" x2=\"",
                      Num(x), "\" y2=\"", Num(top + height + 5), "\" stroke=\"#333333\"/>\n");
      Text(out, x, top + height + 20, TickLabel(t, x_axis, x_step), kTickSize, "middle");
    }
  }
  absl::StrAppend(out, "<rect x=\"", Num(left), "\" y=\"", Num(top), "\" width=\"", Num(width),
                  "\" height=\"", Num(height), "\" fill=\"none\" stroke=\"#333333\"/>\n");
  Text(out, left + width / 2, top + height + 44, x_axis.label, kLabelSize, "middle");
  const double yl = left - 58, ym = top + height / 2;
  Text(out, yl, ym, y_axis.label, kLabelSize, "middle",
       absl::StrCat("transform=\"rotate(-90 ", Num(yl), " ", Num(ym), ")\""));
  absl::StrAppend(out, "</g>\n");
}

absl::Status CheckName(absl::string_view what, size_t index, const std::string& name) {
  if (name.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(what, " ", index, ": empty name"));
  }
  return absl::OkStatus();
}

absl::Status ValidateLinePlot(const LinePlot& plot) {
  if (plot.series.empty()) return absl::InvalidArgumentError("line plot: no series");
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const LineSeries& s = plot.series[i];
    if (absl::Status st = CheckName("series", i, s.name); !st.ok()) return st;
    if (s.x.size() != s.y.size()) {
      return absl::InvalidArgumentError(absl::StrCat("series '", s.name, "': ", s.x.size(),
                                                     " x values but ", s.y.size(), " y values"));
    }
    if ((!s.lo.empty() || !s.hi.empty()) &&
        (s.lo.size() != s.x.size() || s.hi.size() != s.x.size())) {
      return absl::InvalidArgumentError(absl::StrCat(
          "series '", s.name, "': band needs lo and hi for each of the ", s.x.size(), " points"));
    }
    for (size_t k = 0; k < s.x.size(); ++k) {
      if (!std::isfinite(s.x[k])) {
        return absl::InvalidArgumentError(
            absl::StrCat("series '", s.name, "': x[", k, "] is not finite"));
      }
    }
  }
  return absl::OkStatus();
}

// Index runs [begin, end) of points where `ok` holds, for lines and bands with gaps.
template <typename F>
std::vector<std::pair<size_t, size_t>> Runs(size_t n, F ok) {
  std::vector<std::pair<size_t, size_t>> runs;
  size_t k = 0;
  while (k < n) {
    while (k < n && !ok(k)) ++k;
    const size_t begin = k;
    while (k < n && ok(k)) ++k;
    if (k > begin) runs.push_back({begin, k});
  }
  return runs;
}

// The canvas width that fits the title (bold) and every note line.
// The canvas width that fits the title (bold) and the banner; notes wrap to it (WrapNotes).
double FitWidth(double width, double left, absl::string_view title, absl::string_view banner) {
  width = std::max(width, left + TextWidth(title, kTitleSize) * 1.1 + 16);
  width = std::max(width, left + TextWidth(banner, kBannerSize) * 1.1 + 16);
  return width;
}

double LegendWidth(const std::vector<std::string>& names) {
  double w = 0;
  for (const std::string& n : names) w = std::max(w, TextWidth(n, kTickSize));
  return std::min(260.0, std::max(110.0, w + 44));
}

}  // namespace

std::string EscapeXml(absl::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        if (c < 0x20 && ch != '\t' && ch != '\n' && ch != '\r') break;  // Not allowed in XML.
        out.push_back(ch);
    }
  }
  return out;
}

std::vector<double> NiceTicks(double lo, double hi, int target, bool integer_only) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {0, 1};
  if (lo > hi) std::swap(lo, hi);
  if (hi - lo < 1e-12) {
    lo -= 0.5;
    hi += 0.5;
  }
  target = std::max(2, target);
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * mag >= raw * (1 - 1e-9)) {
      step = m * mag;
      break;
    }
  }
  if (integer_only) step = std::max(1.0, std::ceil(step - 1e-9));
  const double first = std::floor(lo / step + 1e-9);
  const double last = std::ceil(hi / step - 1e-9);
  std::vector<double> ticks;
  for (double i = first; i <= last && ticks.size() < 60; i += 1) {
    const double t = i * step;
    ticks.push_back(std::fabs(t) < step * 1e-9 ? 0.0 : t);
  }
  if (ticks.size() < 2) ticks.push_back(ticks.back() + step);
  return ticks;
}

absl::StatusOr<std::string> RenderLinePlot(const LinePlot& plot) {
  if (absl::Status s = ValidateLinePlot(plot); !s.ok()) return s;
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  std::vector<std::string> names;
  bool any_band = false;
  for (const LineSeries& s : plot.series) {
    names.push_back(s.name);
    any_band |= !s.lo.empty();
    for (size_t k = 0; k < s.x.size(); ++k) {
      x_lo = std::min(x_lo, s.x[k]);
      x_hi = std::max(x_hi, s.x[k]);
      for (double v : {s.y[k], s.lo.empty() ? NAN : s.lo[k], s.hi.empty() ? NAN : s.hi[k]}) {
        if (std::isfinite(v)) y_lo = std::min(y_lo, v), y_hi = std::max(y_hi, v);
      }
    }
  }
  const double legend_w = LegendWidth(names);
  const double left = 86, top = plot.banner.empty() ? 52 : 52 + kBannerRoom, height = 320;
  const double width = std::max(360.0, 780 - left - legend_w - 28);
  const double total_w = FitWidth(left + width + 24 + legend_w + 12, left, plot.title, plot.banner);
  const std::vector<std::string> notes = WrapNotes(plot.notes, total_w);
  const double total_h = top + height + 64 + 18 * notes.size() + 8;
  const Range xr = FitRange(plot.x_axis, x_lo, x_hi, 6);
  const Range yr = FitRange(plot.y_axis, y_lo, y_hi, 5);
  const Scale xs{xr.lo, xr.hi, left, left + width};
  const Scale ys{yr.lo, yr.hi, top + height, top};

  std::string out = Header(total_w, total_h, plot.title);
  Text(&out, left, 28, plot.title, kTitleSize, "start", "font-weight=\"bold\"");
  Banner(&out, left, plot.banner);
  Frame(&out, left, top, width, height, plot.x_axis, xr, xs, plot.y_axis, yr, ys);
  absl::StrAppend(&out, "<clipPath id=\"plot-area\"><rect x=\"", Num(left), "\" y=\"", Num(top),
                  "\" width=\"", Num(width), "\" height=\"", Num(height), "\"/></clipPath>\n");
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const LineSeries& s = plot.series[i];
    absl::StrAppend(&out, "<g class=\"series\" data-series=\"", EscapeXml(s.name), "\">\n");
    if (!s.lo.empty()) {
      for (auto [b, e] : Runs(s.x.size(), [&](size_t k) {
             return std::isfinite(s.lo[k]) && std::isfinite(s.hi[k]);
           })) {
        std::vector<std::string> pts;
        for (size_t k = b; k < e; ++k) pts.push_back(absl::StrCat(Num(xs(s.x[k])), ",", Num(ys(s.hi[k]))));
        for (size_t k = e; k-- > b;) pts.push_back(absl::StrCat(Num(xs(s.x[k])), ",", Num(ys(s.lo[k]))));
        absl::StrAppend(&out, "<polygon class=\"band\" points=\"", absl::StrJoin(pts, " "),
                        "\" fill=\"", Colour(i), "\" fill-opacity=\"0.16\" stroke=\"none\" "
                        "clip-path=\"url(#plot-area)\"/>\n");
      }
    }
    for (auto [b, e] : Runs(s.x.size(), [&](size_t k) { return std::isfinite(s.y[k]); })) {
      std::vector<std::string> pts;
      for (size_t k = b; k < e; ++k) pts.push_back(absl::StrCat(Num(xs(s.x[k])), ",", Num(ys(s.y[k]))));
      absl::StrAppend(&out, "<polyline class=\"line\" points=\"", absl::StrJoin(pts, " "),
                      "\" fill=\"none\" clip-path=\"url(#plot-area)\" stroke=\"", Colour(i),
                      "\" stroke-width=\"2.5\"", *Dash(i) ? absl::StrCat(" stroke-dasharray=\"", Dash(i), "\"") : "",
                      "/>\n");
    }
    for (size_t k = 0; k < s.x.size(); ++k) {
      if (!std::isfinite(s.y[k])) continue;
      std::string tip = absl::StrCat(s.name, ": ", ValueText(s.x[k], plot.x_axis.format), ", ",
                                     ValueText(s.y[k], plot.y_axis.format));
      if (!s.lo.empty()) {
        absl::StrAppend(&tip, " [", ValueText(s.lo[k], plot.y_axis.format), ", ",
                        ValueText(s.hi[k], plot.y_axis.format), "]");
      }
      absl::StrAppend(&out, "<circle cx=\"", Num(xs(s.x[k])), "\" cy=\"", Num(ys(s.y[k])),
                      "\" r=\"4\" fill=\"", Colour(i), "\"><title>", EscapeXml(tip),
                      "</title></circle>\n");
    }
    absl::StrAppend(&out, "</g>\n");
  }
  // Legend.
  const double lx = left + width + 24;
  double ly = top + 8;
  absl::StrAppend(&out, "<g class=\"legend\">\n");
  for (size_t i = 0; i < plot.series.size(); ++i) {
    if (!plot.series[i].lo.empty()) {
      absl::StrAppend(&out, "<rect x=\"", Num(lx), "\" y=\"", Num(ly - 7), "\" width=\"28\" "
                      "height=\"14\" fill=\"", Colour(i), "\" fill-opacity=\"0.16\"/>\n");
    }
    absl::StrAppend(&out, "<line x1=\"", Num(lx), "\" y1=\"", Num(ly), "\" x2=\"", Num(lx + 28),
                    "\" y2=\"", Num(ly), "\" stroke=\"", Colour(i), "\" stroke-width=\"2.5\"",
                    *Dash(i) ? absl::StrCat(" stroke-dasharray=\"", Dash(i), "\"") : "", "/>\n");
    Text(&out, lx + 36, ly + 4, plot.series[i].name, kTickSize);
    ly += 22;
  }
  if (any_band) Text(&out, lx, ly + 4, "shaded: interval", kTickSize, "start",
                     "fill=\"#555555\"");
  absl::StrAppend(&out, "</g>\n");
  Notes(&out, notes, top + height + 76);
  absl::StrAppend(&out, "</svg>\n");
  return out;
}

namespace {

// Checks that every series of `chart` has a name and one value (and error bar and sample size,
// if any) per category; widens [*y_lo, *y_hi] to the finite values and collects the names.
absl::Status CheckBarSeries(const GroupedBars& chart, double* y_lo, double* y_hi,
                            std::vector<std::string>* names) {
  const size_t n = chart.categories.size();
  for (size_t i = 0; i < chart.series.size(); ++i) {
    const BarSeries& s = chart.series[i];
    if (absl::Status st = CheckName("series", i, s.name); !st.ok()) return st;
    names->push_back(s.name);
    if (s.values.size() != n) {
      return absl::InvalidArgumentError(absl::StrCat("series '", s.name, "': ", s.values.size(),
                                                     " values for ", n, " categories"));
    }
    if ((!s.lo.empty() || !s.hi.empty()) && (s.lo.size() != n || s.hi.size() != n)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "series '", s.name, "': error bars need lo and hi for each of the ", n, " categories"));
    }
    if (!s.n.empty() && s.n.size() != n) {
      return absl::InvalidArgumentError(absl::StrCat("series '", s.name, "': ", s.n.size(),
                                                     " sample sizes for ", n, " categories"));
    }
    for (size_t k = 0; k < n; ++k) {
      for (double v : {s.values[k], s.lo.empty() ? NAN : s.lo[k], s.hi.empty() ? NAN : s.hi[k]}) {
        if (std::isfinite(v)) *y_lo = std::min(*y_lo, v), *y_hi = std::max(*y_hi, v);
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::string> RenderGroupedBars(const GroupedBars& chart) {
  if (chart.series.empty()) return absl::InvalidArgumentError("bar chart: no series");
  if (chart.categories.empty()) return absl::InvalidArgumentError("bar chart: no categories");
  const size_t n = chart.categories.size();
  double y_lo = 0, y_hi = 0;
  std::vector<std::string> names;
  if (absl::Status st = CheckBarSeries(chart, &y_lo, &y_hi, &names); !st.ok()) return st;
  const size_t m = chart.series.size();
  // Bars narrow as categories grow, so the plot stays within kMaxBarsWidth (a chart of 20
  // tasks x 4 methods is as wide as one of 9 tasks) down to 3 px bars.
  constexpr double kMaxBarsWidth = 640;
  const double bar_w =
      std::clamp((kMaxBarsWidth / n - 10) / m, 3.0, m <= 4 ? 24.0 : 16.0);
  double label_w = 0;
  for (const std::string& c : chart.categories) label_w = std::max(label_w, TextWidth(c, kTickSize));
  const double group_w = std::max(m * bar_w + 10, 20.0);
  const bool rotate = label_w > group_w - 4;
  bool counts = false;  // A row of sample sizes under the bars, where they fit.
  for (const BarSeries& s : chart.series) {
    for (int k : s.n) counts |= TextWidth(absl::StrCat(k), kCountSize) <= bar_w - 4;
  }
  const double count_row = counts ? 13 : 0;
  const double label_h = (rotate ? label_w * 0.64 + 16 : 24) + count_row;
  const double legend_w = LegendWidth(names);
  const double left = 86, top = chart.banner.empty() ? 52 : 52 + kBannerRoom, height = 300;
  // At least wide enough for the bars; wider when the title makes the canvas wider anyway.
  const double width = std::max(
      {360.0, n * group_w, FitWidth(0, left, chart.title, chart.banner) - left - legend_w - 36});
  const double total_w =
      FitWidth(left + width + 24 + legend_w + 12, left, chart.title, chart.banner);
  const std::vector<std::string> notes = WrapNotes(chart.notes, total_w);
  const double axis_label_y = top + height + label_h + 22;
  const double total_h = axis_label_y + 22 + 18 * notes.size() + 8;
  if (y_hi <= y_lo) y_hi = y_lo + 1;
  const Range yr = FitRange(chart.y_axis, y_lo, y_hi, 5);
  const Scale ys{yr.lo, yr.hi, top + height, top};
  const double slot = width / n;

  std::string out = Header(total_w, total_h, chart.title);
  Text(&out, left, 28, chart.title, kTitleSize, "start", "font-weight=\"bold\"");
  Banner(&out, left, chart.banner);
  absl::StrAppend(&out, "<g class=\"axes\">\n");
  const double y_step = TickStep(yr.ticks);
  for (double t : yr.ticks) {
    const double y = ys(t);
    absl::StrAppend(&out, "<line x1=\"", Num(left), "\" y1=\"", Num(y), "\" x2=\"",
                    Num(left + width), "\" y2=\"", Num(y), "\" stroke=\"#dddddd\"/>\n");
    Text(&out, left - 8, y + 4, TickLabel(t, chart.y_axis, y_step), kTickSize, "end");
  }
  for (size_t k = 0; k < n; ++k) {
    const double cx = left + slot * (k + 0.5), ly = top + height + 18 + count_row;
    if (rotate) {
      Text(&out, cx + 4, ly, chart.categories[k], kTickSize, "end",
           absl::StrCat("transform=\"rotate(-40 ", Num(cx + 4), " ", Num(ly), ")\""));
    } else {
      Text(&out, cx, ly, chart.categories[k], kTickSize, "middle");
    }
  }
  absl::StrAppend(&out, "<rect x=\"", Num(left), "\" y=\"", Num(top), "\" width=\"", Num(width),
                  "\" height=\"", Num(height), "\" fill=\"none\" stroke=\"#333333\"/>\n");
  Text(&out, left + width / 2, axis_label_y, chart.x_axis.label, kLabelSize, "middle");
  const double yl = left - 58, ym = top + height / 2;
  Text(&out, yl, ym, chart.y_axis.label, kLabelSize, "middle",
       absl::StrCat("transform=\"rotate(-90 ", Num(yl), " ", Num(ym), ")\""));
  absl::StrAppend(&out, "</g>\n");

  const double zero = ys(std::clamp(0.0, yr.lo, yr.hi));
  for (size_t i = 0; i < m; ++i) {
    const BarSeries& s = chart.series[i];
    absl::StrAppend(&out, "<g class=\"series\" data-series=\"", EscapeXml(s.name), "\">\n");
    for (size_t k = 0; k < n; ++k) {
      if (!std::isfinite(s.values[k])) continue;
      const double x = left + slot * (k + 0.5) - m * bar_w / 2 + i * bar_w;
      const double y = ys(std::clamp(s.values[k], yr.lo, yr.hi));
      std::string tip = absl::StrCat(s.name, ", ", chart.categories[k], ": ",
                                     ValueText(s.values[k], chart.y_axis.format));
      if (!s.lo.empty() && std::isfinite(s.lo[k]) && std::isfinite(s.hi[k])) {
        absl::StrAppend(&tip, " [", ValueText(s.lo[k], chart.y_axis.format), ", ",
                        ValueText(s.hi[k], chart.y_axis.format), "]");
      }
      absl::StrAppend(&out, "<rect x=\"", Num(x + 1), "\" y=\"", Num(std::min(y, zero)),
                      "\" width=\"", Num(bar_w - 2), "\" height=\"", Num(std::fabs(zero - y)),
                      "\" fill=\"", Colour(i), "\"><title>", EscapeXml(tip), "</title></rect>\n");
      if (!s.lo.empty() && std::isfinite(s.lo[k]) && std::isfinite(s.hi[k])) {
        const double cx = x + bar_w / 2, y0 = ys(std::clamp(s.lo[k], yr.lo, yr.hi)),
                     y1 = ys(std::clamp(s.hi[k], yr.lo, yr.hi));
        absl::StrAppend(&out, "<path class=\"error-bar\" d=\"M", Num(cx), " ", Num(y0), "V",
                        Num(y1), "M", Num(cx - 3), " ", Num(y0), "H", Num(cx + 3), "M",
                        Num(cx - 3), " ", Num(y1), "H", Num(cx + 3),
                        "\" stroke=\"#222222\" stroke-width=\"1.2\" fill=\"none\"/>\n");
      }
      // The sample size under its bar, where the bars are wide enough for the number.
      if (counts && !s.n.empty() && TextWidth(absl::StrCat(s.n[k]), kCountSize) <= bar_w - 4) {
        Text(&out, x + bar_w / 2, top + height + 12, absl::StrCat(s.n[k]), kCountSize, "middle",
             "class=\"n\" fill=\"#555555\"");
      }
    }
    absl::StrAppend(&out, "</g>\n");
  }
  const double lx = left + width + 24;
  double ly = top + 8;
  absl::StrAppend(&out, "<g class=\"legend\">\n");
  for (size_t i = 0; i < m; ++i) {
    absl::StrAppend(&out, "<rect x=\"", Num(lx), "\" y=\"", Num(ly - 7), "\" width=\"14\" "
                    "height=\"14\" fill=\"", Colour(i), "\"/>\n");
    Text(&out, lx + 22, ly + 4, chart.series[i].name, kTickSize);
    ly += 22;
  }
  absl::StrAppend(&out, "</g>\n");
  Notes(&out, notes, axis_label_y + 30);
  absl::StrAppend(&out, "</svg>\n");
  return out;
}

namespace {

// Text boxes in flight-path figures, estimated as the header promises: 0.6 x font-size per
// glyph, 0.8 x font-size above the baseline and 0.2 x below.
constexpr double kGlyphWidth = 0.6, kAscent = 0.8, kDescent = 0.2;
constexpr double kPi = 3.14159265358979323846;

struct Box {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool Overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  bool Inside(const Box& o) const {
    return x0 >= o.x0 && x1 <= o.x1 && y0 >= o.y0 && y1 <= o.y1;
  }
};

size_t Glyphs(absl::string_view text) {
  size_t glyphs = 0;
  for (unsigned char c : text) glyphs += (c & 0xC0) != 0x80;
  return glyphs;
}

double LabelWidth(absl::string_view text, double size) {
  return Glyphs(text) * size * kGlyphWidth;
}

Box TextBox(double x, double y, absl::string_view text, double size, absl::string_view anchor) {
  const double w = LabelWidth(text, size);
  const double x0 = anchor == "middle" ? x - w / 2 : anchor == "end" ? x - w : x;
  return {x0, y - kAscent * size, x0 + w, y + kDescent * size};
}

// Where a label would like to go: its baseline and anchor.
struct LabelSpot {
  double x = 0, y = 0;
  absl::string_view anchor;
};

// Places labels inside a panel so that none is clipped by it, none covers another and, where
// there is room, none covers a marker or an arrow: a label goes to the first of its preferred
// spots that is free, else to the nearest free line below or above the first (moved into the
// panel), else beside it. Labels of points that coincide are therefore stacked.
class LabelLayout {
 public:
  explicit LabelLayout(Box bounds) : bounds_(bounds) {}

  // Something drawn that labels should not cover.
  void Avoid(Box box) { marks_.push_back(box); }

  // The baseline and anchor at which to print `text`; remembers its box.
  LabelSpot Place(const std::vector<LabelSpot>& spots, absl::string_view text, double size) {
    for (bool avoid_marks : {true, false}) {
      for (const LabelSpot& spot : spots) {
        const Box box = TextBox(spot.x, spot.y, text, size, spot.anchor);
        if (box.Inside(bounds_) && Free(box, avoid_marks)) {
          labels_.push_back(box);
          return spot;
        }
      }
    }
    LabelSpot at = spots.front();
    const Box want = TextBox(at.x, at.y, text, size, at.anchor);
    if (want.x0 < bounds_.x0) at.x += bounds_.x0 - want.x0;
    if (want.x1 > bounds_.x1) at.x -= want.x1 - bounds_.x1;
    if (want.y0 < bounds_.y0) at.y += bounds_.y0 - want.y0;
    if (want.y1 > bounds_.y1) at.y -= want.y1 - bounds_.y1;
    const double row = size * (kAscent + kDescent) + 1;
    const double column = want.x1 - want.x0 + 4;
    for (bool avoid_marks : {true, false}) {
      for (int c = 0; c < 9; ++c) {
        const double cx = at.x + ((c + 1) / 2) * column * (c % 2 ? 1 : -1);  // 0, +1, -1, +2, ...
        for (int r = 0; r < 81; ++r) {
          const double cy = at.y + ((r + 1) / 2) * row * (r % 2 ? 1 : -1);
          const Box box = TextBox(cx, cy, text, size, at.anchor);
          if (box.Inside(bounds_) && Free(box, avoid_marks)) {
            labels_.push_back(box);
            return {cx, cy, at.anchor};
          }
        }
      }
    }
    labels_.push_back(TextBox(at.x, at.y, text, size, at.anchor));  // More than the panel holds.
    return at;
  }

 private:
  bool Free(const Box& box, bool avoid_marks) const {
    for (const Box& p : labels_) {
      if (box.Overlaps(p)) return false;
    }
    if (avoid_marks) {
      for (const Box& m : marks_) {
        if (box.Overlaps(m)) return false;
      }
    }
    return true;
  }

  Box bounds_;
  std::vector<Box> labels_;
  std::vector<Box> marks_;
};

// `text` broken into lines of at most `max_glyphs` at spaces (and at its own newlines); a word
// longer than a line is cut.
std::vector<std::string> Wrap(absl::string_view text, size_t max_glyphs) {
  std::vector<std::string> lines;
  max_glyphs = std::max<size_t>(max_glyphs, 8);
  for (absl::string_view para : absl::StrSplit(text, '\n')) {
    std::string line;
    size_t line_glyphs = 0;
    for (absl::string_view word : absl::StrSplit(para, ' ', absl::SkipEmpty())) {
      size_t glyphs = Glyphs(word);
      if (line_glyphs > 0 && line_glyphs + 1 + glyphs > max_glyphs) {
        lines.push_back(std::move(line));
        line.clear();
        line_glyphs = 0;
      }
      while (line_glyphs == 0 && glyphs > max_glyphs) {  // Cut at a glyph boundary.
        size_t bytes = 0, taken = 0;
        while (bytes < word.size() && (taken < max_glyphs || (word[bytes] & 0xC0) == 0x80)) {
          taken += (word[bytes] & 0xC0) != 0x80;
          ++bytes;
        }
        lines.emplace_back(word.substr(0, bytes));
        word.remove_prefix(bytes);
        glyphs = Glyphs(word);
      }
      if (word.empty()) continue;
      if (line_glyphs > 0) line += ' ', ++line_glyphs;
      absl::StrAppend(&line, word);
      line_glyphs += glyphs;
    }
    if (!line.empty()) lines.push_back(std::move(line));  // Blank lines are dropped.
  }
  return lines;
}

double NormalYaw(double yaw) {
  const double y = base::WrapDeg360(yaw);
  return y >= 360 - 0.005 ? 0 : y;
}

// An arrow from (x, y) pointing along `yaw` on a North-up, East-right panel. The reference
// arrow is longer and wider so that a flown arrow drawn over it in the same direction leaves
// it showing.
Box HeadingArrow(std::string* out, double x, double y, double yaw, bool reference,
                 const char* colour, absl::string_view tip) {
  const double len = reference ? 26 : 19, head = reference ? 8 : 7, half = reference ? 5 : 4;
  const double rad = yaw * kPi / 180, ux = std::sin(rad), uy = -std::cos(rad);
  const double tx = x + len * ux, ty = y + len * uy;
  const double bx = tx - head * ux, by = ty - head * uy;
  absl::StrAppend(out, "<g class=\"heading\" data-yaw=\"", Num(NormalYaw(yaw)), "\"><title>",
                  EscapeXml(tip), "</title><line x1=\"", Num(x), "\" y1=\"", Num(y), "\" x2=\"",
                  Num(bx), "\" y2=\"", Num(by), "\" stroke=\"", colour, "\" stroke-width=\"",
                  reference ? "3" : "2", "\"/><polygon points=\"", Num(tx), ",", Num(ty), " ",
                  Num(bx - half * uy), ",", Num(by + half * ux), " ", Num(bx + half * uy), ",",
                  Num(by - half * ux), "\" fill=\"", colour, "\"/></g>\n");
  return {std::min(x, tx) - half, std::min(y, ty) - half, std::max(x, tx) + half,
          std::max(y, ty) + half};
}

// One panel of a flight-path plot: which world coordinate goes on which screen axis.
struct PanelView {
  std::string name;
  Axis x_axis, y_axis;
  double (*h)(const NedPoint&);
  double (*v)(const NedPoint&);
  bool headings = false;  // Draw heading arrows (only meaningful seen from above).
};

double North(const NedPoint& p) { return p.x; }
double East(const NedPoint& p) { return p.y; }
double Altitude(const NedPoint& p) { return -p.z; }

// Markers on the same pixel share one label ("3,4"): where it points and the actions it names.
struct ActionLabel {
  double x, y;
  std::vector<int> numbers;
};

// The heading arrows of `path` in a panel, each kept clear of the labels placed later.
void DrawHeadings(std::string* out, const FlightPath& path, const PanelView& view,
                  const Scale& hs, const Scale& vs, const char* colour, LabelLayout* layout) {
  double last_x = NAN, last_y = NAN, last_yaw = NAN;
  for (const NedPoint& p : path.headings) {
    if (std::isnan(p.yaw)) continue;
    const double x = hs(view.h(p)), y = vs(view.v(p)), yaw = NormalYaw(p.yaw);
    // A call that neither moved nor turned (a query, a wait) would only redraw the arrow.
    const double turn = std::fabs(yaw - last_yaw);
    if (std::fabs(x - last_x) < 0.5 && std::fabs(y - last_y) < 0.5 &&
        std::min(turn, 360 - turn) < 0.5) {
      continue;
    }
    last_x = x, last_y = y, last_yaw = yaw;
    layout->Avoid(HeadingArrow(out, x, y, yaw, path.reference, colour,
                               absl::StrCat(path.reference ? "expected heading " : "heading ",
                                            absl::StrFormat("%.0f", yaw), " deg")));
  }
}

// The action-number labels of `path` in the panel `clip`, placed where `layout` has room.
void DrawLabels(std::string* out, const FlightPath& path, const std::string& clip,
                const std::vector<ActionLabel>& labels, LabelLayout* layout) {
  if (labels.empty()) return;
  absl::StrAppend(out, "<g class=\"labels\" data-series=\"", EscapeXml(path.name),
                  "\" data-panel=\"", clip, "\">\n");
  for (const ActionLabel& l : labels) {
    bool mismatch = false;
    for (const ActionMarker& a : path.actions) {
      if (a.mismatch && std::find(l.numbers.begin(), l.numbers.end(), a.number) !=
                            l.numbers.end()) {
        mismatch = true;
      }
    }
    std::vector<std::string> names;
    for (int n : l.numbers) names.push_back(absl::StrCat(path.reference ? "E" : "", n));
    const std::string text = absl::StrJoin(names, ",");
    // Flown labels preferably above-right, reference labels below-left, so both stay
    // readable where the paths coincide.
    const std::vector<LabelSpot> spots =
        path.reference
            ? std::vector<LabelSpot>{{l.x - 8, l.y + 17, "end"}, {l.x + 8, l.y + 17, "start"},
                                     {l.x - 8, l.y - 8, "end"}, {l.x + 8, l.y - 8, "start"}}
            : std::vector<LabelSpot>{{l.x + 8, l.y - 8, "start"}, {l.x - 8, l.y - 8, "end"},
                                     {l.x + 8, l.y + 17, "start"}, {l.x - 8, l.y + 17, "end"}};
    const LabelSpot at = layout->Place(spots, text, kTickSize);
    Text(out, at.x, at.y, text, kTickSize, at.anchor,
         absl::StrCat("fill=\"", mismatch ? kMismatch : (path.reference ? kReference : "#111111"),
                      "\"", mismatch ? " font-weight=\"bold\"" : ""));
  }
  absl::StrAppend(out, "</g>\n");
}

void DrawPanel(std::string* out, const FlightPathPlot& plot, const PanelView& view, double left,
               double top, double size) {
  double h_lo = std::numeric_limits<double>::infinity(), h_hi = -h_lo, v_lo = h_lo, v_hi = -h_lo;
  auto grow = [&](const NedPoint& p) {
    h_lo = std::min(h_lo, view.h(p)), h_hi = std::max(h_hi, view.h(p));
    v_lo = std::min(v_lo, view.v(p)), v_hi = std::max(v_hi, view.v(p));
  };
  for (const FlightPath& path : plot.paths) {
    for (const NedPoint& p : path.points) grow(p);
    for (const ActionMarker& a : path.actions) grow(a.at);
    for (const NedPoint& p : path.headings) grow(p);
  }
  // Same metres per pixel on both axes: the larger extent sets the scale and the other axis is
  // centred on its data. The margin leaves room for a heading arrow and a label at the edge.
  constexpr double kMarginPx = 40;
  const double extent =
      std::max({h_hi - h_lo, v_hi - v_lo, 4.0}) * size / (size - 2 * kMarginPx);
  const double hc = (h_lo + h_hi) / 2, vc = (v_lo + v_hi) / 2;
  Range hr, vr;
  hr.lo = hc - extent / 2, hr.hi = hc + extent / 2;
  vr.lo = vc - extent / 2, vr.hi = vc + extent / 2;
  for (double t : NiceTicks(hr.lo, hr.hi, 6)) if (t >= hr.lo && t <= hr.hi) hr.ticks.push_back(t);
  for (double t : NiceTicks(vr.lo, vr.hi, 6)) if (t >= vr.lo && t <= vr.hi) vr.ticks.push_back(t);
  const Scale hs{hr.lo, hr.hi, left, left + size};
  const Scale vs{vr.lo, vr.hi, top + size, top};
  Text(out, left + size / 2, top - 10, view.name, kLabelSize, "middle", "font-weight=\"bold\"");
  Frame(out, left, top, size, size, view.x_axis, hr, hs, view.y_axis, vr, vs);
  const std::string clip = absl::StrCat("panel-", view.name == "Top-down" ? "top" : "side");
  absl::StrAppend(out, "<clipPath id=\"", clip, "\"><rect x=\"", Num(left), "\" y=\"", Num(top),
                  "\" width=\"", Num(size), "\" height=\"", Num(size), "\"/></clipPath>\n");
  // Labels are placed once every marker and arrow of the panel is known, and drawn outside the
  // clipped groups (the layout keeps them inside the frame).
  LabelLayout layout({left + 2, top + 2, left + size - 2, top + size - 2});
  std::vector<std::vector<ActionLabel>> labels(plot.paths.size());
  size_t flown = 0;
  for (size_t i = 0; i < plot.paths.size(); ++i) {
    const FlightPath& path = plot.paths[i];
    const char* colour = path.reference ? kReference : PathColour(flown++);
    absl::StrAppend(out, "<g class=\"series\" data-series=\"", EscapeXml(path.name),
                    "\" data-panel=\"", clip, "\" clip-path=\"url(#", clip, ")\">\n");
    std::vector<std::string> pts;
    for (const NedPoint& p : path.points) pts.push_back(absl::StrCat(Num(hs(view.h(p))), ",", Num(vs(view.v(p)))));
    absl::StrAppend(out, "<polyline class=\"path\" points=\"", absl::StrJoin(pts, " "),
                    "\" fill=\"none\" stroke=\"", colour, "\" stroke-width=\"",
                    path.reference ? "2" : "2.5", "\" stroke-linejoin=\"round\"",
                    path.reference ? " stroke-dasharray=\"7 5\"" : "", "/>\n");
    if (view.headings) DrawHeadings(out, path, view, hs, vs, colour, &layout);
    if (!path.points.empty()) {
      const NedPoint& s = path.points.front();
      absl::StrAppend(out, "<circle class=\"start\" cx=\"", Num(hs(view.h(s))), "\" cy=\"",
                      Num(vs(view.v(s))), "\" r=\"3\" fill=\"#000000\"><title>start</title>"
                      "</circle>\n");
    }
    for (const ActionMarker& a : path.actions) {
      const double x = hs(view.h(a.at)), y = vs(view.v(a.at));
      const char* fill = a.mismatch ? kMismatch : colour;
      const std::string tip = a.tooltip.empty() ? absl::StrCat("action ", a.number) : a.tooltip;
      if (path.reference) {
        absl::StrAppend(out, "<rect class=\"action", a.mismatch ? " mismatch" : "", "\" x=\"",
                        Num(x - 4), "\" y=\"", Num(y - 4), "\" width=\"8\" height=\"8\" "
                        "fill=\"#ffffff\" stroke=\"", fill, "\" stroke-width=\"1.5\"><title>",
                        EscapeXml(tip), "</title></rect>\n");
      } else {
        absl::StrAppend(out, "<circle class=\"action", a.mismatch ? " mismatch" : "",
                        "\" cx=\"", Num(x), "\" cy=\"", Num(y), "\" r=\"",
                        a.mismatch ? "6" : "4.5", "\" fill=\"", fill,
                        "\" stroke=\"#ffffff\" stroke-width=\"1\"><title>", EscapeXml(tip),
                        "</title></circle>\n");
      }
      layout.Avoid({x - 6, y - 6, x + 6, y + 6});
      // Markers on the same pixel share one label, "3,4"; nearby ones get stacked labels.
      bool merged = false;
      for (ActionLabel& l : labels[i]) {
        if (std::fabs(l.x - x) < 6 && std::fabs(l.y - y) < 6) {
          l.numbers.push_back(a.number);
          merged = true;
          break;
        }
      }
      if (!merged) labels[i].push_back({x, y, {a.number}});
    }
    absl::StrAppend(out, "</g>\n");
  }
  for (size_t i = 0; i < plot.paths.size(); ++i) {
    DrawLabels(out, plot.paths[i], clip, labels[i], &layout);
  }
}

// Checks that every path of `plot` has a name and finite points, headings and action
// positions; tells whether any path has a point and whether any action is a mismatch.
absl::Status CheckPaths(const FlightPathPlot& plot, bool* any_point, bool* any_mismatch) {
  auto finite = [](const NedPoint& p) {
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && !std::isinf(p.yaw);
  };
  for (size_t i = 0; i < plot.paths.size(); ++i) {
    const FlightPath& path = plot.paths[i];
    if (absl::Status st = CheckName("path", i, path.name); !st.ok()) return st;
    for (size_t k = 0; k < path.points.size(); ++k) {
      if (!finite(path.points[k])) {
        return absl::InvalidArgumentError(
            absl::StrCat("path '", path.name, "': point ", k, " is not finite"));
      }
    }
    for (size_t k = 0; k < path.headings.size(); ++k) {
      if (!finite(path.headings[k])) {
        return absl::InvalidArgumentError(
            absl::StrCat("path '", path.name, "': heading ", k, " is not at a finite pose"));
      }
    }
    for (size_t k = 0; k < path.actions.size(); ++k) {
      if (!finite(path.actions[k].at)) {
        return absl::InvalidArgumentError(
            absl::StrCat("path '", path.name, "': action ", path.actions[k].number,
                         " is not at a finite position"));
      }
      *any_mismatch |= path.actions[k].mismatch;
    }
    *any_point |= !path.points.empty();
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::string> RenderFlightPaths(const FlightPathPlot& plot) {
  if (plot.paths.empty()) return absl::InvalidArgumentError("flight-path plot: no paths");
  bool any_point = false;
  bool any_mismatch = false;
  if (absl::Status st = CheckPaths(plot, &any_point, &any_mismatch); !st.ok()) return st;
  if (!any_point) return absl::InvalidArgumentError("flight-path plot: every path is empty");

  double n_ext = 0, e_ext = 0;
  {
    double lo_n = 1e300, hi_n = -1e300, lo_e = 1e300, hi_e = -1e300;
    for (const FlightPath& path : plot.paths) {
      for (const NedPoint& p : path.points) {
        lo_n = std::min(lo_n, p.x), hi_n = std::max(hi_n, p.x);
        lo_e = std::min(lo_e, p.y), hi_e = std::max(hi_e, p.y);
      }
    }
    n_ext = hi_n - lo_n;
    e_ext = hi_e - lo_e;
  }
  PanelView top_down{"Top-down", {"East (m)"}, {"North (m)"}, &East, &North};
  top_down.headings = true;
  const PanelView side = n_ext >= e_ext
                             ? PanelView{"Side view", {"North (m)"}, {"Altitude (m)"}, &North,
                                         &Altitude}
                             : PanelView{"Side view", {"East (m)"}, {"Altitude (m)"}, &East,
                                         &Altitude};
  const double size = 380, left1 = 86, top = plot.banner.empty() ? 78 : 78 + kBannerRoom;
  const double gap = 110;
  const double left2 = left1 + size + gap;
  const double legend_x = left1 + 42;

  struct LegendRow {
    std::string text;
    const char* colour;  // Line colour; null = a mismatch dot; "" = no symbol.
    bool dashed;
  };
  std::vector<LegendRow> legend;
  size_t flown = 0;
  for (const FlightPath& path : plot.paths) {
    legend.push_back(
        {absl::StrCat(path.name, path.reference
                                     ? " (squares E1, E2, ...: expected action ends; long grey "
                                       "arrows: expected heading)"
                                     : " (dots 1, 2, ...: detected action ends; arrows: heading "
                                       "after each skill call)"),
         path.reference ? kReference : PathColour(flown++), path.reference});
  }
  legend.push_back(
      {"black dot: start; numbers: action order (E: expected); arrows: top-down panel only", "",
       false});
  if (any_mismatch) {
    legend.push_back(
        {"mismatching action (not within tolerance of ground truth)", nullptr, false});
  }
  // Wide enough for the panels' tick labels, the bold title and every legend row; notes wrap.
  double total_w = left2 + size + 30;
  total_w = std::max(total_w, left1 + LabelWidth(plot.title, kTitleSize) * 1.1 + 16);
  total_w = std::max(total_w, left1 + LabelWidth(plot.banner, kBannerSize) * 1.1 + 16);
  for (const LegendRow& row : legend) {
    total_w = std::max(total_w, legend_x + LabelWidth(row.text, kTickSize) + 16);
  }
  std::vector<std::string> note_lines;
  const size_t note_glyphs =
      static_cast<size_t>((total_w - 32) / (kNoteSize * kGlyphWidth));
  for (const std::string& note : plot.notes) {
    for (std::string& line : Wrap(note, note_glyphs)) note_lines.push_back(std::move(line));
  }
  const double legend_y = top + size + 76;
  const double notes_y = legend_y + 20 * legend.size() + 14;
  const double total_h = notes_y + 18 * note_lines.size() + 4;

  std::string out = Header(total_w, total_h, plot.title);
  Text(&out, left1, 28, plot.title, kTitleSize, "start", "font-weight=\"bold\"");
  Banner(&out, left1, plot.banner);
  DrawPanel(&out, plot, top_down, left1, top, size);
  DrawPanel(&out, plot, side, left2, top, size);
  absl::StrAppend(&out, "<g class=\"legend\">\n");
  double ly = legend_y;
  for (const LegendRow& row : legend) {
    if (row.colour == nullptr) {
      absl::StrAppend(&out, "<circle cx=\"", Num(left1 + 16), "\" cy=\"", Num(ly),
                      "\" r=\"6\" fill=\"", kMismatch, "\"/>\n");
    } else if (*row.colour != '\0') {
      absl::StrAppend(&out, "<line x1=\"", Num(left1), "\" y1=\"", Num(ly), "\" x2=\"",
                      Num(left1 + 32), "\" y2=\"", Num(ly), "\" stroke=\"", row.colour,
                      "\" stroke-width=\"2.5\"", row.dashed ? " stroke-dasharray=\"7 5\"" : "",
                      "/>\n");
    }
    Text(&out, legend_x, ly + 4, row.text, kTickSize);
    ly += 20;
  }
  absl::StrAppend(&out, "</g>\n");
  Notes(&out, note_lines, notes_y);
  absl::StrAppend(&out, "</svg>\n");
  return out;
}

}  // namespace scoring
}  // namespace uavfarm
