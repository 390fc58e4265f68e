#include "scoring/render.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "scoring/report_tables.h"
#include "scoring/table.h"
#include "tests/unit/scoring/paper_reconstruction.h"

namespace uavfarm {
namespace scoring {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// Golden files live in tests/data/scoring/. Run with UAVFARM_UPDATE_GOLDEN=1 to rewrite them
// after an intended change, then review the diff.
void ExpectGolden(const std::string& name, const std::string& actual) {
  const std::string path = absl::StrCat(UAVFARM_SOURCE_DIR, "/tests/data/scoring/", name);
  const char* update = std::getenv("UAVFARM_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    std::ofstream out(path, std::ios::binary);
    out << actual;
    ASSERT_TRUE(out.good()) << "could not write " << path;
    return;
  }
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in.good()) << "missing golden file " << path
                         << " (run with UAVFARM_UPDATE_GOLDEN=1 to create it)";
  std::stringstream expected_stream;
  expected_stream << in.rdbuf();
  const std::string expected = expected_stream.str();
  if (actual == expected) return;
  // Report the first differing line rather than two whole documents.
  std::istringstream a(actual), e(expected);
  std::string a_line, e_line;
  int line = 1;
  while (true) {
    const bool a_more = static_cast<bool>(std::getline(a, a_line));
    const bool e_more = static_cast<bool>(std::getline(e, e_line));
    if (!a_more && !e_more) break;
    if (a_more != e_more || a_line != e_line) {
      ADD_FAILURE() << path << ":" << line << " differs (UAVFARM_UPDATE_GOLDEN=1 rewrites it)\n"
                    << "  expected: " << (e_more ? e_line : "<end of file>") << "\n"
                    << "  actual:   " << (a_more ? a_line : "<end of output>");
      return;
    }
    ++line;
  }
  ADD_FAILURE() << path << " differs in line endings or a trailing newline";
}

void ExpectAllGoldens(const std::string& stem, const Table& table) {
  for (TableFormat format :
       {TableFormat::kMarkdown, TableFormat::kCsv, TableFormat::kJson, TableFormat::kLatex}) {
    absl::StatusOr<std::string> text = RenderTable(table, format);
    ASSERT_TRUE(text.ok()) << text.status();
    ExpectGolden(absl::StrCat(stem, ".", TableFormatExtension(format)), *text);
  }
}

// A small table touching every feature: groups, alignment, every cell kind, emphasis,
// special characters for each format, a rule, notes.
Table EdgeTable() {
  Table table;
  table.title = "Edge cases: 100% & more_stuff";
  table.label = "tab:edge";
  table.groups = {{"", 1}, {"Group \"A\", first", 2}, {"", 1}};
  table.columns = {{"Name", Align::kLeft}, {"Value", Align::kRight}, {"Range", Align::kCenter},
                   {"Note|pipe", Align::kLeft}};
  table.AddRow({Cell::Text("plain"), Cell::Number(0.38490017945975, 3), Cell::Range(1.0 / 3, 1),
                Cell::Text("a, b")});
  table.AddRow({Cell::Text("quote \"q\""), Cell::Percent(0.85).Emphasize(),
                Cell::Range(0.66, 0.8221, 1, NumberFormat::kPercent), Cell::Text("line1\nline2")});
  table.AddRow({Cell::Text("$x_1$ {#} ~^\\"), Cell::Number(-0.0001, 3),
                Cell::Number(std::numeric_limits<double>::quiet_NaN()), Cell::Empty()})
      .rule_before = true;
  table.AddRow({Cell::Text("<tag>"), Cell::Number(2, 0), Cell::Range(0, 0, 2), Cell::Text("|")});
  table.notes = {"n = 3 repetitions; 95% bootstrap percentile interval, B = 10000.",
                 "Second note."};
  return table;
}

TEST(RenderTest, EdgeTableGoldens) { ExpectAllGoldens("edge", EdgeTable()); }

// Field quoting itself is base::CsvField's (tests/unit/base/csv_test.cc).
TEST(RenderTest, CsvQuotesPerRfc4180) {
  std::string csv = *RenderCsv(EdgeTable());
  // Every record ends in CRLF; the header flattens groups.
  EXPECT_EQ(csv.substr(0, csv.find("\r\n")),
            "Name,\"Group \"\"A\"\", first / Value\",\"Group \"\"A\"\", first / Range\",Note|pipe");
  EXPECT_EQ(csv.substr(csv.size() - 2), "\r\n");
}

TEST(RenderTest, LatexEscapesSpecialCharacters) {
  EXPECT_EQ(EscapeLatex("100% & $5 #1 a_b {c}"), "100\\% \\& \\$5 \\#1 a\\_b \\{c\\}");
  EXPECT_EQ(EscapeLatex("~^\\"), "\\textasciitilde{}\\textasciicircum{}\\textbackslash{}");
  EXPECT_EQ(EscapeLatex("<>|"), "\\textless{}\\textgreater{}\\textbar{}");
  std::string tex = *RenderLatex(EdgeTable());
  EXPECT_THAT(tex, HasSubstr("\\toprule"));
  EXPECT_THAT(tex, HasSubstr("\\multicolumn{2}{c}{Group \"A\", first}"));
  EXPECT_THAT(tex, HasSubstr("\\cmidrule(lr){2-3}"));
  EXPECT_THAT(tex, HasSubstr("\\textbf{85.0\\%}"));
  EXPECT_THAT(tex, HasSubstr("\\bottomrule"));
  EXPECT_THAT(tex, HasSubstr("\\begin{tabular}{lrcl}"));
}

// pdflatex (UTF-8 input, no extra packages) stops at a character it has no definition for:
// the report's Δ, −, ×, — and friends are spelled as LaTeX.
TEST(RenderTest, LatexSpellsNonAsciiCharactersForPdflatex) {
  EXPECT_EQ(EscapeLatex("ΔSR = A − B, 2 × 3 — ±1°"),
            "$\\Delta$SR = A $-$ B, 2 $\\times$ 3 --- $\\pm$1\\textdegree{}");
  EXPECT_EQ(EscapeLatex("≤ ≥ → “q” …"), "$\\leq$ $\\geq$ $\\rightarrow$ ``q'' \\dots{}");
  EXPECT_EQ(EscapeLatex("café"), "café");          // Latin-1 letters are defined.
  EXPECT_EQ(EscapeLatex("漢 \xff x"), "? ? x");  // Anything else, and invalid UTF-8.
  const std::string tex = *RenderLatex(EdgeTable());
  for (unsigned char c : tex) EXPECT_LT(c, 0x80);
}

// A table's provenance is where each format is read: the CSV (which has no title or notes) on
// every record, the Markdown title, the LaTeX caption as printed text, a JSON field; and a
// table without one carries nothing of it.
TEST(RenderTest, ProvenanceIsCarriedByEveryFormatAndAbsentWithoutIt) {
  Table table = EdgeTable();
  table.provenance = "SYNTHETIC LLM";
  const std::string csv = *RenderCsv(table);
  std::vector<std::string> records;
  for (size_t at = 0; at < csv.size();) {
    const size_t end = csv.find("\r\n", at);
    records.push_back(csv.substr(at, end - at));
    at = end + 2;
  }
  ASSERT_EQ(records.size(), 1 + table.rows.size());
  EXPECT_EQ(records[0].substr(0, 16), "Provenance,Name,");
  for (size_t r = 1; r < records.size(); ++r) {
    EXPECT_EQ(records[r].substr(0, 14), "SYNTHETIC LLM,") << records[r];
  }
  EXPECT_THAT(*RenderMarkdown(table), HasSubstr("**SYNTHETIC LLM: Edge cases: 100% & more_stuff**"));
  EXPECT_THAT(*RenderLatex(table),
              HasSubstr("\\caption{\\textbf{SYNTHETIC LLM}: Edge cases: 100\\% \\& more\\_stuff}"));
  EXPECT_EQ(nlohmann::json::parse(*RenderJson(table))["provenance"], "SYNTHETIC LLM");

  table.provenance.clear();
  for (TableFormat format :
       {TableFormat::kMarkdown, TableFormat::kCsv, TableFormat::kJson, TableFormat::kLatex}) {
    const std::string text = *RenderTable(table, format);
    EXPECT_THAT(text, Not(HasSubstr("SYNTHETIC"))) << TableFormatExtension(format);
    EXPECT_THAT(text, Not(HasSubstr("rovenance"))) << TableFormatExtension(format);
  }
}

// The paper's Table IV (4 methods x std and interval) is wider than the article's line: the
// LaTeX splits it into two stacked tabulars of two methods each, both naming the tasks.
TEST(RenderTest, AWideLatexTableIsSplitIntoPartsThatRepeatTheRowNames) {
  Table table;
  table.title = "Spread";
  table.groups = {{"", 1}, {"GSCE", 2}, {"Self-Refine", 2}, {"Numerical", 2}, {"CLGSCE", 2}};
  table.columns.push_back({"Task", Align::kLeft});
  for (int g = 0; g < 4; ++g) {
    table.columns.push_back({"Std", Align::kCenter});
    table.columns.push_back({"95% CI", Align::kCenter});
  }
  for (int t = 1; t <= 3; ++t) {
    std::vector<Cell> row = {Cell::Text(absl::StrCat("advanced/", t))};
    for (int g = 0; g < 4; ++g) {
      row.push_back(Cell::Number(0.385));
      row.push_back(Cell::Range(0.333, 1));
    }
    table.AddRow(row);
  }
  const std::string tex = *RenderLatex(table);
  size_t tabulars = 0;
  for (size_t at = tex.find("\\begin{tabular}{lcccc}"); at != std::string::npos;
       at = tex.find("\\begin{tabular}{lcccc}", at + 1)) {
    ++tabulars;
  }
  EXPECT_EQ(tabulars, 2u) << tex;
  EXPECT_THAT(tex, HasSubstr("\\multicolumn{2}{c}{GSCE} & \\multicolumn{2}{c}{Self-Refine} \\\\"));
  EXPECT_THAT(tex, HasSubstr("\\multicolumn{2}{c}{Numerical} & \\multicolumn{2}{c}{CLGSCE} \\\\"));
  // Only one caption: it is one table.
  EXPECT_EQ(tex.find("\\caption"), tex.rfind("\\caption"));

  // Parts of 30 rows would stack taller than a page: the second goes to a float of its own,
  // headed as the continuation (a float cannot break across pages).
  for (int t = 4; t <= 30; ++t) table.AddRow(table.rows[0].cells);
  table.provenance = "SYNTHETIC LLM";
  const std::string tall = *RenderLatex(table);
  EXPECT_NE(tall.find("\\begin{table}"), tall.rfind("\\begin{table}"));
  EXPECT_THAT(tall, HasSubstr("{\\textbf{SYNTHETIC LLM}: Spread (continued, part 2 of 2)\\par}"));
  EXPECT_EQ(tall.find("\\caption"), tall.rfind("\\caption"));
}

// Rows that would make a float taller than a page (\\textheight 550 pt) are split into runs of
// rows, each in a float of its own headed as the continuation; every row is printed once, in
// order, and the notes come after the last run. Wrapped text counts by the lines it needs.
TEST(RenderTest, ATallLatexTableIsSplitIntoFloatsOfRowsThatFitAPage) {
  Table table;
  table.title = "Per task";
  table.columns = {{"Task", Align::kLeft}, {"Value", Align::kRight}};
  for (int t = 1; t <= 120; ++t) {
    table.AddRow({Cell::Text(absl::StrCat("basic/", t)), Cell::Number(t / 1000.0)});
  }
  table.notes = {"n = 120 tasks."};
  const std::string tex = *RenderLatex(table);
  std::vector<std::string> floats;
  for (size_t at = tex.find("\\begin{table}"); at != std::string::npos;) {
    const size_t end = tex.find("\\end{table}", at);
    floats.push_back(tex.substr(at, end - at));
    at = tex.find("\\begin{table}", end);
  }
  ASSERT_GE(floats.size(), 3u) << tex;
  size_t next = 1;
  for (size_t f = 0; f < floats.size(); ++f) {
    size_t rows = 0;
    for (size_t at = floats[f].find("basic/"); at != std::string::npos;
         at = floats[f].find("basic/", at + 1)) {
      EXPECT_EQ(floats[f].substr(at, floats[f].find(' ', at) - at), absl::StrCat("basic/", next));
      ++next;
      ++rows;
    }
    EXPECT_LE(rows * 11, 550u - 60) << "float " << f;  // 11 pt a row, room for the head.
    EXPECT_EQ(floats[f].find("n = 120 tasks.") != std::string::npos, f + 1 == floats.size());
    if (f > 0) {
      EXPECT_THAT(floats[f], HasSubstr(absl::StrCat("Per task (continued, part ", f + 1, " of ",
                                                    floats.size(), ")")));
    }
  }
  EXPECT_EQ(next, 121u);
  EXPECT_EQ(tex.find("\\caption"), tex.rfind("\\caption"));

  // Ten rows fit, however short; ten rows of a paragraph each do not.
  Table prose;
  prose.title = "Prompts";
  prose.columns = {{"Text", Align::kLeft}, {"Source", Align::kLeft}};
  std::string paragraph;
  for (int w = 0; w < 120; ++w) absl::StrAppend(&paragraph, "word", w, " ");
  for (int r = 0; r < 10; ++r) prose.AddRow({Cell::Text("short"), Cell::Text("short")});
  EXPECT_EQ(RenderLatex(prose)->find("continued"), std::string::npos);
  for (auto& row : prose.rows) row.cells[1] = Cell::Text(paragraph);
  EXPECT_THAT(*RenderLatex(prose), HasSubstr("Prompts (continued, part 2 of"));
}

TEST(RenderTest, MarkdownEscapesPipesAndFlattensGroups) {
  std::string md = *RenderMarkdown(EdgeTable());
  EXPECT_THAT(md, HasSubstr("| Name | Group \"A\", first / Value |"));
  EXPECT_THAT(md, HasSubstr("Note\\|pipe"));
  EXPECT_THAT(md, HasSubstr("|:---|---:|:---:|:---|"));
  EXPECT_THAT(md, HasSubstr("**85.0%**"));
  EXPECT_THAT(md, HasSubstr("line1 line2"));
}

TEST(RenderTest, JsonKeepsValues) {
  nlohmann::json json = nlohmann::json::parse(*RenderJson(EdgeTable()));
  EXPECT_EQ(json["title"], "Edge cases: 100% & more_stuff");
  EXPECT_EQ(json["columns"][1]["group"], "Group \"A\", first");
  const auto& first = json["rows"][0]["cells"];
  EXPECT_EQ(first[1]["kind"], "number");
  EXPECT_DOUBLE_EQ(first[1]["value"].get<double>(), 0.38490017945975);
  EXPECT_EQ(first[1]["formatted"], "0.385");
  EXPECT_DOUBLE_EQ(first[2]["lo"].get<double>(), 1.0 / 3);
  EXPECT_TRUE(json["rows"][2]["cells"][2]["value"].is_null());  // NaN.
  EXPECT_TRUE(json["rows"][2]["cells"][3].is_null());           // Empty.
  EXPECT_EQ(json["rows"][1]["cells"][1]["emphasis"], true);
  EXPECT_EQ(json["rows"][2]["rule_before"], true);
  EXPECT_EQ(json["notes"].size(), 2u);
}

TEST(FormatCellTest, NumbersPercentsIntervals) {
  EXPECT_EQ(FormatCell(Cell::Number(0.38490017, 3)), "0.385");
  EXPECT_EQ(FormatCell(Cell::Number(-0.0001, 3)), "0.000");
  EXPECT_EQ(FormatCell(Cell::Number(-0.5, 1)), "-0.5");
  EXPECT_EQ(FormatCell(Cell::Percent(0.985)), "98.5%");
  EXPECT_EQ(FormatCell(Cell::Range(0.611, 0.944)), "[0.611, 0.944]");
  EXPECT_EQ(FormatCell(Cell::Number(std::nan(""))), "n/a");
  EXPECT_EQ(FormatCell(Cell::Empty()), "");
}

TEST(ValidateTableTest, ShapeErrorsNameTheRow) {
  Table table = EdgeTable();
  table.rows[2].cells.pop_back();
  absl::StatusOr<std::string> out = RenderMarkdown(table);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.status().message(), HasSubstr("row 2 has 3 cells but the table has 4 columns"));
  table = EdgeTable();
  table.groups[1].span = 3;
  EXPECT_THAT(RenderCsv(table).status().message(), HasSubstr("span 5 columns"));
  table = EdgeTable();
  table.label = "bad label}";
  EXPECT_THAT(RenderLatex(table).status().message(), HasSubstr("label"));
  table = EdgeTable();
  table.rows[0].cells[1].precision = 40;
  EXPECT_THAT(RenderJson(table).status().message(), HasSubstr("row 0, column 1"));
  EXPECT_FALSE(RenderJson(Table()).ok());
}

TEST(ParseTableFormatTest, Names) {
  EXPECT_EQ(*ParseTableFormat("md"), TableFormat::kMarkdown);
  EXPECT_EQ(*ParseTableFormat("latex"), TableFormat::kLatex);
  EXPECT_EQ(*ParseTableFormat("tex"), TableFormat::kLatex);
  EXPECT_THAT(ParseTableFormat("xlsx").status().message(), HasSubstr("\"xlsx\""));
}

class PaperTableRenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    lengths_ = paper::GroundTruthLengths(std::string(UAVFARM_CLGSCE_DIR) +
                                         "/ground_truth/advanced.txt");
    ASSERT_EQ(lengths_.size(), static_cast<size_t>(paper::kTasks));
    options_.seed = 2025;
  }

  std::vector<EpisodeScore> Episodes(const paper::MethodColumn& method) const {
    std::vector<EpisodeScore> episodes;
    for (int t = 0; t < paper::kTasks; ++t) {
      for (int r = 0; r < paper::kRepetitions; ++r) {
        episodes.push_back(
            MakeEpisodeScore(absl::StrCat(t + 1), r, method.correct[t][r], lengths_[t]));
      }
    }
    return episodes;
  }

  std::vector<int> lengths_;
  SummaryOptions options_;
};

TEST_F(PaperTableRenderTest, TableFourGoldens) {
  std::vector<MethodTaskSpread> methods;
  for (const paper::MethodColumn& m : paper::Methods()) {
    const std::vector<EpisodeScore> episodes = Episodes(m);
    methods.push_back(
        {m.name, *SummarizeTasks(episodes, options_), *AggregateEpisodes(episodes, options_)});
  }
  absl::StatusOr<Table> table = TaskSpreadTable(
      "Standard deviation and 95% interval of completeness, advanced tasks", methods, options_,
      "CLGSCE");
  ASSERT_TRUE(table.ok()) << table.status();
  table->label = "tab:advanced-spread";
  ExpectAllGoldens("table4", *table);
}

TEST_F(PaperTableRenderTest, TableThreeGoldens) {
  std::vector<MethodSuiteResults> rows;
  for (const paper::MethodColumn& m : paper::Methods()) {
    rows.push_back({m.name, {*AggregateEpisodes(Episodes(m), options_)}});
  }
  absl::StatusOr<Table> table = MethodSummaryTable("SR and completeness", {"Advanced"}, rows);
  ASSERT_TRUE(table.ok()) << table.status();
  // CLGSCE is bold in both columns, as in the paper.
  EXPECT_TRUE(table->rows[3].cells[1].emphasis);
  EXPECT_TRUE(table->rows[3].cells[2].emphasis);
  EXPECT_FALSE(table->rows[0].cells[1].emphasis);
  ExpectAllGoldens("table3", *table);
}

TEST(ReportTablesTest, MismatchedMethodsAreRejected) {
  auto task = [](const char* id) {
    TaskSummary summary;
    summary.task_id = id;
    return summary;
  };
  MethodTaskSpread a{"A", {task("1"), task("2")}, Aggregate()};
  MethodTaskSpread b{"B", {task("1"), task("3")}, Aggregate()};
  absl::StatusOr<Table> table = TaskSpreadTable("t", {a, b}, SummaryOptions());
  ASSERT_FALSE(table.ok());
  EXPECT_THAT(table.status().message(), HasSubstr("method \"B\": task 1 is \"3\""));
  EXPECT_FALSE(MethodSummaryTable("t", {"basic", "advanced"}, {{"A", {Aggregate()}}}).ok());
}

}  // namespace
}  // namespace scoring
}  // namespace uavfarm
