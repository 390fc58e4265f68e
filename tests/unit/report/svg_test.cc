#include "scoring/svg.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/unit/report/svg_text_boxes.h"
#include "tests/unit/report/xml_util.h"

namespace uavfarm::scoring {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing_xml::XmlDoc;

LinePlot CapPlot() {
  LinePlot plot;
  plot.title = "Success rate vs iteration cap";
  plot.x_axis = {"Iteration cap (refinements)", AxisFormat::kNumber, 0, 0, true};
  plot.y_axis = {"Success rate (%)", AxisFormat::kPercent, 0, 1};
  LineSeries a{"clgsce", {0, 1, 2, 3}, {0.5, 0.7, 0.85, 0.9}, {0.3, 0.5, 0.7, 0.75},
               {0.7, 0.85, 0.95, 0.97}};
  LineSeries b{"gsce", {0, 1, 2, 3}, {0.6, NAN, 0.6, 0.6}, {}, {}};
  plot.series = {a, b};
  plot.notes = {"n per point: 60 (20 × 3)", "Band: 95% Wilson"};
  return plot;
}

TEST(SvgTest, LinePlotIsXmlWithOneGroupPerSeriesAndOneMarkerPerPoint) {
  absl::StatusOr<std::string> svg = RenderLinePlot(CapPlot());
  ASSERT_TRUE(svg.ok()) << svg.status();
  XmlDoc doc(*svg);
  ASSERT_TRUE(doc.ok()) << *svg;
  EXPECT_THAT(doc.Select("//s:g[@class='series']/@data-series"), ElementsAre("clgsce", "gsce"));
  EXPECT_EQ(doc.Count("//s:g[@data-series='clgsce']/s:circle"), 4u);
  // The NaN point is a gap: no marker, and the line breaks in two.
  EXPECT_EQ(doc.Count("//s:g[@data-series='gsce']/s:circle"), 3u);
  EXPECT_EQ(doc.Count("//s:g[@data-series='gsce']/s:polyline"), 2u);
  EXPECT_EQ(doc.Count("//s:g[@data-series='clgsce']/s:polygon[@class='band']"), 1u);
  EXPECT_EQ(doc.Count("//s:g[@data-series='gsce']/s:polygon"), 0u);
  // Values travel in the tooltips, with the band.
  EXPECT_THAT(doc.Select("//s:g[@data-series='clgsce']/s:circle/s:title"),
              ElementsAre("clgsce: 0, 50.0% [30.0%, 70.0%]", "clgsce: 1, 70.0% [50.0%, 85.0%]",
                          "clgsce: 2, 85.0% [70.0%, 95.0%]", "clgsce: 3, 90.0% [75.0%, 97.0%]"));
  // Axis labels with units, percent ticks, integer cap ticks, legend and notes.
  const auto texts = doc.Select("//s:text");
  EXPECT_THAT(texts, ::testing::Contains("Iteration cap (refinements)"));
  EXPECT_THAT(texts, ::testing::Contains("Success rate (%)"));
  EXPECT_THAT(texts, ::testing::Contains("100%"));
  EXPECT_THAT(texts, ::testing::Contains("n per point: 60 (20 × 3)"));
  EXPECT_THAT(texts, ::testing::Not(::testing::Contains("0.5")));  // Integer ticks only.
  EXPECT_EQ(doc.Count("//s:g[@class='legend']/s:text"), 3u);        // 2 series + band key.
}

TEST(SvgTest, HigherValuesAreDrawnHigher) {
  absl::StatusOr<std::string> svg = RenderLinePlot(CapPlot());
  XmlDoc doc(*svg);
  const auto cy = doc.Select("//s:g[@data-series='clgsce']/s:circle/@cy");
  ASSERT_EQ(cy.size(), 4u);
  for (size_t i = 1; i < cy.size(); ++i) EXPECT_LT(std::stod(cy[i]), std::stod(cy[i - 1]));
}

TEST(SvgTest, SameFigureGivesByteIdenticalText) {
  EXPECT_EQ(*RenderLinePlot(CapPlot()), *RenderLinePlot(CapPlot()));
}

TEST(SvgTest, NamesWithMarkupAreEscapedAndRoundTrip) {
  LinePlot plot = CapPlot();
  plot.title = "A <b> & \"c\"";
  plot.series[0].name = "self_refine <x> & 'y'";
  absl::StatusOr<std::string> svg = RenderLinePlot(plot);
  ASSERT_TRUE(svg.ok());
  XmlDoc doc(*svg);
  ASSERT_TRUE(doc.ok());
  EXPECT_THAT(doc.Select("//s:g[@class='series']/@data-series"),
              ElementsAre("self_refine <x> & 'y'", "gsce"));
  EXPECT_THAT(doc.Select("/s:svg/s:title"), ElementsAre("A <b> & \"c\""));
}

TEST(SvgTest, MalformedFiguresAreRejectedNamingTheSeries) {
  LinePlot plot = CapPlot();
  plot.series[1].y.pop_back();
  absl::StatusOr<std::string> svg = RenderLinePlot(plot);
  EXPECT_EQ(svg.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(svg.status().message(), HasSubstr("series 'gsce'"));
  plot = CapPlot();
  plot.series[0].x[2] = NAN;
  EXPECT_THAT(RenderLinePlot(plot).status().message(), HasSubstr("x[2] is not finite"));
  EXPECT_FALSE(RenderLinePlot(LinePlot{}).ok());

  GroupedBars bars;
  bars.categories = {"1", "2"};
  bars.series = {{"gsce", {1, 2, 3}, {}, {}, {}}};
  EXPECT_THAT(RenderGroupedBars(bars).status().message(),
              HasSubstr("series 'gsce': 3 values for 2 categories"));
  FlightPathPlot paths;
  paths.paths = {{"flown", {{0, 0, 0}, {NAN, 0, 0}}, {}, false, {}}};
  EXPECT_THAT(RenderFlightPaths(paths).status().message(), HasSubstr("point 1 is not finite"));
}

TEST(SvgTest, GroupedBarsHaveOneRectPerValueAndErrorBars) {
  GroupedBars chart;
  chart.title = "Failed repetitions per task";
  chart.categories = {"1", "2", "3"};
  chart.x_axis.label = "Task";
  chart.y_axis = {"Failed repetitions (count)", AxisFormat::kNumber, 0, 0, true};
  chart.series = {{"gsce", {3, 0, 2}, {}, {}, {}},
                  {"clgsce", {1, NAN, 0}, {0.5, NAN, 0}, {1.5, NAN, 1}, {}}};
  absl::StatusOr<std::string> svg = RenderGroupedBars(chart);
  ASSERT_TRUE(svg.ok()) << svg.status();
  XmlDoc doc(*svg);
  ASSERT_TRUE(doc.ok());
  EXPECT_THAT(doc.Select("//s:g[@class='series']/@data-series"), ElementsAre("gsce", "clgsce"));
  EXPECT_THAT(doc.Select("//s:g[@data-series='gsce']/s:rect/s:title"),
              ElementsAre("gsce, 1: 3", "gsce, 2: 0", "gsce, 3: 2"));
  EXPECT_EQ(doc.Count("//s:g[@data-series='clgsce']/s:rect"), 2u);  // NaN = no bar.
  EXPECT_EQ(doc.Count("//s:g[@data-series='clgsce']/s:path[@class='error-bar']"), 2u);
  // The 3-failure bar is three times as tall as... at least taller than the 2-failure bar.
  const auto h = doc.Select("//s:g[@data-series='gsce']/s:rect/@height");
  EXPECT_GT(std::stod(h[0]), std::stod(h[2]));
  EXPECT_NEAR(std::stod(h[0]) / std::stod(h[2]), 1.5, 1e-3);
}

TEST(SvgTest, LongCategoryLabelsAreRotatedNotOverprinted) {
  GroupedBars chart;
  chart.title = "t";
  for (int i = 0; i < 12; ++i) chart.categories.push_back(absl::StrCat("advanced/task-", i));
  chart.series = {{"gsce", std::vector<double>(12, 1.0), {}, {}, {}}};
  XmlDoc doc(*RenderGroupedBars(chart));
  ASSERT_TRUE(doc.ok());
  EXPECT_EQ(doc.Count("//s:text[contains(@transform,'rotate(-40')]"), 12u);
}

TEST(SvgTest, FlightPathsDrawBothPanelsNumberActionsAndHighlightMismatches) {
  FlightPathPlot plot;
  plot.title = "Episode e1";
  FlightPath truth{"ground truth", {{0, 0, -10}, {5, 0, -10}, {5, 5, -10}}, {}, true, {}};
  truth.actions = {{1, {5, 0, -10}, false, "expected 1"}, {2, {5, 5, -10}, true, "expected 2"}};
  FlightPath flown{"flown", {{0, 0, -10}, {2.5, 0, -10}, {5, 0, -10}, {5, 8, -12}},
                   {}, false, {}};
  flown.actions = {{1, {5, 0, -10}, false, "action 1"}, {2, {5, 8, -12}, true, "action 2"}};
  plot.paths = {truth, flown};
  absl::StatusOr<std::string> svg = RenderFlightPaths(plot);
  ASSERT_TRUE(svg.ok()) << svg.status();
  XmlDoc doc(*svg);
  ASSERT_TRUE(doc.ok());
  // Each path appears once per panel.
  EXPECT_THAT(doc.Select("//s:g[@class='series']/@data-series"),
              ElementsAre("ground truth", "flown", "ground truth", "flown"));
  EXPECT_THAT(doc.Select("//s:g[@class='series']/@data-panel"),
              ElementsAre("panel-top", "panel-top", "panel-side", "panel-side"));
  EXPECT_EQ(doc.Count("//s:g[@data-series='flown']/s:polyline"), 2u);
  EXPECT_EQ(doc.Count("//s:g[@data-series='flown']/s:circle[@class='action mismatch']"), 2u);
  EXPECT_EQ(doc.Count("//s:g[@data-series='ground truth']/s:rect[@class='action mismatch']"), 2u);
  const auto texts = doc.Select("//s:text");
  for (const char* t : {"Top-down", "Side view", "East (m)", "North (m)", "Altitude (m)", "1", "2"}) {
    EXPECT_THAT(texts, ::testing::Contains(t)) << t;
  }
  // Top-down is to scale: 5 m north and 5 m east are the same number of pixels.
  const auto pts = doc.Select("(//s:g[@data-series='ground truth'])[1]/s:polyline/@points");
  ASSERT_EQ(pts.size(), 1u);
  double x0, y0, x1, y1, x2, y2;
  ASSERT_EQ(std::sscanf(pts[0].c_str(), "%lf,%lf %lf,%lf %lf,%lf", &x0, &y0, &x1, &y1, &x2, &y2), 6);
  EXPECT_NEAR(x1, x0, 1e-6);               // North is up: x (east) unchanged.
  EXPECT_LT(y1, y0);                       // ... and y decreases going north.
  EXPECT_NEAR(x2 - x1, y0 - y1, 0.02);     // Equal metres per pixel.
}

// The direction an arrow <line> points in, as a heading on a North-up, East-right panel.
double ArrowHeading(const XmlDoc& doc, const std::string& line) {
  auto at = [&](const char* a) { return std::stod(doc.Select(absl::StrCat(line, "/@", a))[0]); };
  const double deg = std::atan2(at("x2") - at("x1"), at("y1") - at("y2")) * 180 / M_PI;
  return deg < -0.01 ? deg + 360 : deg;
}

double ArrowLength(const XmlDoc& doc, const std::string& line) {
  auto at = [&](const char* a) { return std::stod(doc.Select(absl::StrCat(line, "/@", a))[0]); };
  return std::hypot(at("x2") - at("x1"), at("y2") - at("y1"));
}

TEST(SvgTest, FlightPathsDrawHeadingArrowsInTheTopDownPanel) {
  FlightPathPlot plot;
  plot.title = "Turn in place";
  FlightPath truth{"ground truth", {{0, 0, -10, 0}, {5, 0, -10, 0}, {5, 0, -10, 90}},
                   {}, true, {}};
  truth.headings = {{5, 0, -10, 0}, {5, 0, -10, 90}};
  FlightPath flown{"flown", {{0, 0, -10, 0}, {5, 0, -10, 0}, {5, 0, -10, 270}},
                   {}, false, {}};
  // -90 is drawn as 270; a pose without a known heading gets no arrow; a repeat of the same
  // pose (a call that did not move) no second one.
  flown.headings = {{5, 0, -10, 0}, {5, 0, -10, -90}, {5, 0, -10, -90}, {0, 0, -10}};
  plot.paths = {truth, flown};
  absl::StatusOr<std::string> svg = RenderFlightPaths(plot);
  ASSERT_TRUE(svg.ok()) << svg.status();
  XmlDoc doc(*svg);
  ASSERT_TRUE(doc.ok()) << *svg;
  const std::string top_flown = "//s:g[@data-series='flown'][@data-panel='panel-top']";
  const std::string top_truth = "//s:g[@data-series='ground truth'][@data-panel='panel-top']";
  EXPECT_THAT(doc.Select(top_flown + "/s:g[@class='heading']/@data-yaw"), ElementsAre("0", "270"));
  EXPECT_THAT(doc.Select(top_truth + "/s:g[@class='heading']/@data-yaw"), ElementsAre("0", "90"));
  EXPECT_EQ(doc.Count("//s:g[@data-panel='panel-side']//s:g[@class='heading']"), 0u);
  // The geometry points where the heading says: 90 = east (right), 270 = west (left).
  const std::string flown_turn = "(" + top_flown + "/s:g[@class='heading'])[2]/s:line";
  const std::string truth_turn = "(" + top_truth + "/s:g[@class='heading'])[2]/s:line";
  EXPECT_NEAR(ArrowHeading(doc, "(" + top_flown + "/s:g[@class='heading'])[1]/s:line"), 0, 0.5);
  EXPECT_NEAR(ArrowHeading(doc, flown_turn), 270, 0.5);
  EXPECT_NEAR(ArrowHeading(doc, truth_turn), 90, 0.5);
  // The expected arrow is longer, so a flown arrow over it in the same direction leaves it seen.
  EXPECT_GT(ArrowLength(doc, truth_turn), ArrowLength(doc, flown_turn) + 4);
  EXPECT_THAT(doc.Select(top_truth + "/s:g[@class='heading']/s:title"),
              ElementsAre("expected heading 0 deg", "expected heading 90 deg"));

  plot.paths[1].headings[0].yaw = INFINITY;
  EXPECT_THAT(RenderFlightPaths(plot).status().message(),
              HasSubstr("heading 0 is not at a finite"));
}

TEST(SvgTest, FlightPathLabelsAreNeverClippedNorPrintedOverEachOther) {
  FlightPathPlot plot;
  plot.title = "Episode 0123456789abcdef — advanced/7, clgsce, repetition 2";
  FlightPath truth{"ground truth", {{0, 0, -10, 0}}, {}, true, {}};
  FlightPath flown{"flown (iteration 3) of a method whose name is rather long", {{0, 0, -10, 0}},
                   {}, false, {}};
  // Action ends 0.5 m apart (a few pixels: too far apart to share a label, too close for
  // labels side by side), both paths' markers on the same spots, and actions in the corners
  // of the panel, where labels would run out of it (the last two share one label).
  int n = 0;
  for (int k = 0; k < 6; ++k) {
    const NedPoint p{0, 0.5 * k, -10, 90.0 * k};
    flown.points.push_back(p);
    truth.points.push_back(p);
    flown.actions.push_back({++n, p, k % 2 == 1, ""});
    truth.actions.push_back({n, p, false, ""});
    flown.headings.push_back(p);
  }
  for (const NedPoint& p : {NedPoint{20, 0, -10, 0}, NedPoint{20, 20, -30, 90},
                            NedPoint{0, 20, -30, 180}, NedPoint{0, 20.05, -30, 270}}) {
    flown.points.push_back(p);
    truth.points.push_back(p);
    flown.actions.push_back({++n, p, false, ""});
    truth.actions.push_back({n, p, true, ""});
    truth.headings.push_back(p);
  }
  plot.paths = {truth, flown};
  plot.notes = {"Iteration 3: 7 of 10 expected actions matched (completeness 70.0%).",
                absl::StrCat("Task: ", std::string(60, 'x'), " ",
                             "Fly a square with 5-meter sides, turning right at each corner, "
                             "then climb 20 meters, fly to the tower, circle it twice at a "
                             "radius of 8 meters, take a photo facing its door and come back "
                             "to land where you took off. Report the battery level."),
                "Runtime error: Traceback (most recent call last):\n  File \"main.py\", line 3\n"
                "NameError: name 'aw' is not defined"};
  absl::StatusOr<std::string> svg = RenderFlightPaths(plot);
  ASSERT_TRUE(svg.ok()) << svg.status();
  XmlDoc doc(*svg);
  ASSERT_TRUE(doc.ok()) << *svg;
  EXPECT_THAT(testing_xml::TextLayoutProblems(doc), ::testing::IsEmpty());
  // Every number is printed once per panel, outside the clipped groups.
  std::vector<std::string> numbers;
  for (const std::string& label : doc.Select("//s:g[@class='labels']/s:text")) {
    for (absl::string_view number : absl::StrSplit(label, ',')) numbers.emplace_back(number);
  }
  for (int k = 1; k <= n; ++k) {
    EXPECT_EQ(std::count(numbers.begin(), numbers.end(), absl::StrCat(k)), 2) << k;
    EXPECT_EQ(std::count(numbers.begin(), numbers.end(), absl::StrCat("E", k)), 2) << k;
  }
  EXPECT_THAT(numbers, ::testing::Contains("6").Times(2));
  EXPECT_GE(doc.Count("//s:g[@class='labels']/s:text"), 20u);  // Labels 1-6 stacked, not merged.
  EXPECT_EQ(doc.Count("//s:g[@clip-path]//s:text"), 0u);
  // Long notes wrap into lines of the figure's width, at spaces and at their own newlines.
  const auto texts = doc.Select("//s:text");
  EXPECT_THAT(texts, ::testing::Contains("NameError: name 'aw' is not defined"));
  EXPECT_THAT(absl::StrJoin(texts, " "), HasSubstr(plot.notes[1]));  // Nothing lost.
  for (const std::string& t : texts) EXPECT_NE(t, plot.notes[1]);     // But not on one line.
  EXPECT_THAT(texts, ::testing::Contains("  File \"main.py\", line 3").Times(0));
  EXPECT_THAT(texts, ::testing::Contains("File \"main.py\", line 3"));
}

// The width of the canvas an SVG declares.
double SvgWidth(const std::string& svg) {
  XmlDoc doc(svg);
  const std::vector<std::string> w = doc.Select("/s:svg/@width");
  return w.empty() ? 0 : std::stod(w[0]);
}

// A banner (where the numbers come from) is visible text under the title of every kind of
// figure, inside the canvas; without one nothing is drawn.
TEST(SvgTest, ABannerIsPrintedUnderTheTitleOfEveryFigure) {
  const std::string banner = "SYNTHETIC LLM: not evidence about any language model";
  LinePlot line = CapPlot();
  GroupedBars bars;
  bars.title = "Failures";
  bars.categories = {"1", "2"};
  bars.series = {{"gsce", {1, 2}, {}, {}, {}}};
  FlightPathPlot flight;
  flight.title = "Episode";
  flight.paths = {{"flown", {{0, 0, -10, 0}, {5, 0, -10, 0}}, {}, false, {}}};
  for (bool with : {false, true}) {
    line.banner = bars.banner = flight.banner = with ? banner : "";
    for (const std::string& svg : {*RenderLinePlot(line), *RenderGroupedBars(bars),
                                   *RenderFlightPaths(flight)}) {
      XmlDoc doc(svg);
      ASSERT_TRUE(doc.ok());
      const std::vector<std::string> shown = doc.Select("//s:text[@class='banner']");
      EXPECT_EQ(shown, with ? std::vector<std::string>{banner} : std::vector<std::string>{});
      if (!with) continue;
      // Inside the canvas: 0.58 x 13 px per glyph from x, and under the title's baseline.
      const double x = std::stod(doc.Select("//s:text[@class='banner']/@x")[0]);
      EXPECT_LE(x + banner.size() * 13 * 0.6, SvgWidth(svg));
      EXPECT_GT(std::stod(doc.Select("//s:text[@class='banner']/@y")[0]), 28);
    }
  }
}

// Long notes wrap at the figure's width instead of widening it (which left most of a
// figure empty), and a bar chart of many categories keeps a bounded width.
TEST(SvgTest, NotesWrapAndManyBarsStayWithinABoundedWidth) {
  LinePlot plot = CapPlot();
  plot.notes = {std::string(400, 'n')};
  plot.notes[0] = absl::StrJoin(std::vector<std::string>(60, "word"), " ");
  absl::StatusOr<std::string> svg = RenderLinePlot(plot);
  ASSERT_TRUE(svg.ok());
  EXPECT_LT(SvgWidth(*svg), 900);
  XmlDoc doc(*svg);
  EXPECT_GE(doc.Count("//s:text[starts-with(., 'word')]"), 2u);

  GroupedBars bars;
  bars.title = "Failed repetitions per task";
  for (int t = 1; t <= 20; ++t) bars.categories.push_back(absl::StrCat(t));
  for (const char* m : {"gsce", "self_refine", "numerical", "clgsce"}) {
    BarSeries s{m, std::vector<double>(20, 1), {}, {}, std::vector<int>(20, 3)};
    bars.series.push_back(s);
  }
  svg = RenderGroupedBars(bars);
  ASSERT_TRUE(svg.ok()) << svg.status();
  EXPECT_LT(SvgWidth(*svg), 1000);
  XmlDoc many(*svg);
  EXPECT_EQ(many.Count("//s:rect[s:title]"), 80u);
}

// The sample size behind each bar is printed under it when the bars are wide enough.
TEST(SvgTest, SampleSizesArePrintedUnderTheBars) {
  GroupedBars bars;
  bars.title = "Completeness of failed episodes";
  bars.categories = {"Low", "High"};
  bars.y_axis = {"Completeness (%)", AxisFormat::kPercent, 0, 1};
  bars.series = {{"gsce", {0.5, 0.7}, {0.3, 0.5}, {0.7, 0.9}, {4, 12}},
                 {"clgsce", {0.6, NAN}, {NAN, NAN}, {NAN, NAN}, {1, 0}}};
  absl::StatusOr<std::string> svg = RenderGroupedBars(bars);
  ASSERT_TRUE(svg.ok()) << svg.status();
  XmlDoc doc(*svg);
  EXPECT_THAT(doc.Select("//s:text[@class='n']"), ElementsAre("4", "12", "1"));
  EXPECT_EQ(doc.Count("//s:path[@class='error-bar']"), 2u);
  bars.series[0].n = {1};
  EXPECT_EQ(RenderGroupedBars(bars).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(SvgTest, NiceTicksCoverTheRangeWithRoundSteps) {
  EXPECT_THAT(NiceTicks(0, 1, 5), ElementsAre(0, 0.2, 0.4, 0.6000000000000001, 0.8, 1));
  EXPECT_THAT(NiceTicks(0, 10, 6, true), ElementsAre(0, 2, 4, 6, 8, 10));
  EXPECT_THAT(NiceTicks(0, 2, 6, true), ElementsAre(0, 1, 2));
  const auto t = NiceTicks(0.013, 0.087, 5);
  EXPECT_LE(t.front(), 0.013);
  EXPECT_GE(t.back(), 0.087);
  const auto point = NiceTicks(3, 3);  // A point range is widened around the point.
  EXPECT_LT(point.front(), 3);
  EXPECT_GT(point.back(), 3);
}

}  // namespace
}  // namespace uavfarm::scoring
