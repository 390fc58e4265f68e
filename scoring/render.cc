#include "scoring/render.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "base/csv.h"
#include "nlohmann/json.hpp"

namespace uavfarm {
namespace scoring {
namespace {

constexpr char kProvenanceColumn[] = "Provenance";

std::string MarkdownEscape(absl::string_view text) {
  return absl::StrReplaceAll(text, {{"|", "\\|"}, {"\r\n", " "}, {"\n", " "}, {"\r", " "}});
}

std::string MarkdownCell(const Cell& cell) {
  std::string text = MarkdownEscape(FormatCell(cell));
  if (cell.emphasis && !text.empty()) return absl::StrCat("**", text, "**");
  return text;
}

std::string LatexCell(const Cell& cell) {
  std::string text = EscapeLatex(FormatCell(cell));
  if (cell.emphasis && !text.empty()) return absl::StrCat("\\textbf{", text, "}");
  return text;
}

char LatexAlign(Align align) {
  switch (align) {
    case Align::kLeft:
      return 'l';
    case Align::kCenter:
      return 'c';
    case Align::kRight:
      return 'r';
  }
  return 'c';
}

nlohmann::ordered_json JsonNumber(double value) {
  if (!std::isfinite(value)) return nullptr;
  return value;
}

nlohmann::ordered_json JsonCell(const Cell& cell) {
  nlohmann::ordered_json out;
  switch (cell.kind) {
    case Cell::Kind::kEmpty:
      return nullptr;
    case Cell::Kind::kText:
      out["kind"] = "text";
      out["text"] = cell.text;
      break;
    case Cell::Kind::kNumber:
      out["kind"] = "number";
      out["value"] = JsonNumber(cell.value);
      break;
    case Cell::Kind::kInterval:
      out["kind"] = "interval";
      out["lo"] = JsonNumber(cell.value);
      out["hi"] = JsonNumber(cell.value_hi);
      break;
  }
  if (cell.kind != Cell::Kind::kText) {
    out["format"] = cell.format == NumberFormat::kPercent ? "percent" : "fixed";
    out["precision"] = cell.precision;
    out["formatted"] = FormatCell(cell);
  }
  if (cell.emphasis) out["emphasis"] = true;
  if (!cell.episodes.empty()) out["episodes"] = cell.episodes;
  return out;
}

// "PROVENANCE: title", or the title alone.
std::string TitleWithProvenance(const Table& table) {
  if (table.provenance.empty()) return table.title;
  if (table.title.empty()) return table.provenance;
  return absl::StrCat(table.provenance, ": ", table.title);
}

}  // namespace

absl::StatusOr<TableFormat> ParseTableFormat(absl::string_view name) {
  if (name == "markdown" || name == "md") return TableFormat::kMarkdown;
  if (name == "csv") return TableFormat::kCsv;
  if (name == "json") return TableFormat::kJson;
  if (name == "latex" || name == "tex") return TableFormat::kLatex;
  return absl::InvalidArgumentError(absl::StrCat(
      "unknown table format \"", name, "\"; known formats: markdown, csv, json, latex"));
}

absl::string_view TableFormatExtension(TableFormat format) {
  switch (format) {
    case TableFormat::kMarkdown:
      return "md";
    case TableFormat::kCsv:
      return "csv";
    case TableFormat::kJson:
      return "json";
    case TableFormat::kLatex:
      return "tex";
  }
  return "txt";
}

absl::StatusOr<std::string> RenderTable(const Table& table, TableFormat format) {
  switch (format) {
    case TableFormat::kMarkdown:
      return RenderMarkdown(table);
    case TableFormat::kCsv:
      return RenderCsv(table);
    case TableFormat::kJson:
      return RenderJson(table);
    case TableFormat::kLatex:
      return RenderLatex(table);
  }
  return absl::InvalidArgumentError("unknown table format");
}

absl::StatusOr<std::string> RenderMarkdown(const Table& table) {
  absl::Status status = ValidateTable(table);
  if (!status.ok()) return status;
  std::string out;
  const std::string title = TitleWithProvenance(table);
  if (!title.empty()) absl::StrAppend(&out, "**", MarkdownEscape(title), "**\n\n");
  std::vector<std::string> headers;
  std::vector<std::string> rules;
  for (size_t c = 0; c < table.columns.size(); ++c) {
    headers.push_back(MarkdownEscape(FlatHeader(table, c)));
    switch (table.columns[c].align) {
      case Align::kLeft:
        rules.push_back(":---");
        break;
      case Align::kCenter:
        rules.push_back(":---:");
        break;
      case Align::kRight:
        rules.push_back("---:");
        break;
    }
  }
  absl::StrAppend(&out, "| ", absl::StrJoin(headers, " | "), " |\n");
  absl::StrAppend(&out, "|", absl::StrJoin(rules, "|"), "|\n");
  for (const Row& row : table.rows) {
    std::vector<std::string> cells;
    for (const Cell& cell : row.cells) cells.push_back(MarkdownCell(cell));
    absl::StrAppend(&out, "| ", absl::StrJoin(cells, " | "), " |\n");
  }
  if (!table.notes.empty()) {
    out += "\n";
    for (const std::string& note : table.notes) absl::StrAppend(&out, "- ", note, "\n");
  }
  return out;
}

absl::StatusOr<std::string> RenderCsv(const Table& table) {
  absl::Status status = ValidateTable(table);
  if (!status.ok()) return status;
  std::string out;
  std::vector<std::string> fields;
  // A CSV travels without its title and notes: the provenance goes on every record.
  const bool provenance = !table.provenance.empty();
  if (provenance) fields.push_back(kProvenanceColumn);
  for (size_t c = 0; c < table.columns.size(); ++c) {
    fields.push_back(base::CsvField(FlatHeader(table, c)));
  }
  absl::StrAppend(&out, absl::StrJoin(fields, ","), "\r\n");
  for (const Row& row : table.rows) {
    fields.clear();
    if (provenance) fields.push_back(base::CsvField(table.provenance));
    for (const Cell& cell : row.cells) fields.push_back(base::CsvField(FormatCell(cell)));
    absl::StrAppend(&out, absl::StrJoin(fields, ","), "\r\n");
  }
  return out;
}

absl::StatusOr<std::string> RenderJson(const Table& table) {
  absl::Status status = ValidateTable(table);
  if (!status.ok()) return status;
  nlohmann::ordered_json out;
  out["title"] = table.title;
  out["label"] = table.label;
  if (!table.provenance.empty()) out["provenance"] = table.provenance;
  nlohmann::ordered_json columns = nlohmann::ordered_json::array();
  for (size_t c = 0; c < table.columns.size(); ++c) {
    nlohmann::ordered_json column;
    column["header"] = table.columns[c].header;
    std::string group;
    size_t first = 0;
    for (const ColumnGroup& g : table.groups) {
      if (c < first + static_cast<size_t>(g.span)) {
        group = g.label;
        break;
      }
      first += g.span;
    }
    column["group"] = group;
    columns.push_back(std::move(column));
  }
  out["columns"] = std::move(columns);
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const Row& row : table.rows) {
    nlohmann::ordered_json cells = nlohmann::ordered_json::array();
    for (const Cell& cell : row.cells) cells.push_back(JsonCell(cell));
    nlohmann::ordered_json json_row;
    json_row["cells"] = std::move(cells);
    json_row["rule_before"] = row.rule_before;
    rows.push_back(std::move(json_row));
  }
  out["rows"] = std::move(rows);
  out["notes"] = table.notes;
  // Invalid UTF-8 in text is replaced rather than aborting the render.
  return out.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

namespace {

// The LaTeX for a character outside ASCII that pdflatex's default setup (UTF-8 input, OT1 or
// T1 fonts, no extra packages) cannot typeset as it is, or "" when it can.
absl::string_view LatexForCodePoint(char32_t c) {
  switch (c) {
    case U'\u0394': return "$\\Delta$";
    case U'\u03B1': return "$\\alpha$";
    case U'\u03B2': return "$\\beta$";
    case U'\u03B5': return "$\\varepsilon$";
    case U'\u03BC': return "$\\mu$";
    case U'\u03C0': return "$\\pi$";
    case U'\u03C3': return "$\\sigma$";
    case U'\u03C7': return "$\\chi$";
    case U'\u2212': return "$-$";
    case U'\u00D7': return "$\\times$";
    case U'\u00B1': return "$\\pm$";
    case U'\u00B7': return "$\\cdot$";
    case U'\u00B0': return "\\textdegree{}";
    case U'\u00B2': return "\\textsuperscript{2}";
    case U'\u00A0': return "~";
    case U'\u2013': return "--";
    case U'\u2014': return "---";
    case U'\u2018': return "`";
    case U'\u2019': return "'";
    case U'\u201C': return "``";
    case U'\u201D': return "''";
    case U'\u2026': return "\\dots{}";
    case U'\u2190': return "$\\leftarrow$";
    case U'\u2192': return "$\\rightarrow$";
    case U'\u2248': return "$\\approx$";
    case U'\u2260': return "$\\neq$";
    case U'\u2264': return "$\\leq$";
    case U'\u2265': return "$\\geq$";
    case U'\u221A': return "$\\surd$";
    case U'\u221E': return "$\\infty$";
    default: return "";
  }
}

// Decodes the UTF-8 sequence at text[*i] and advances *i past it; an invalid byte decodes as
// U+FFFD and advances by one.
char32_t NextCodePoint(absl::string_view text, size_t* i) {
  const unsigned char b0 = static_cast<unsigned char>(text[*i]);
  int extra = b0 < 0x80 ? 0 : (b0 & 0xE0) == 0xC0 ? 1 : (b0 & 0xF0) == 0xE0 ? 2
                        : (b0 & 0xF8) == 0xF0 ? 3 : -1;
  if (extra < 0 || *i + extra >= text.size()) {
    ++*i;
    return U'\uFFFD';
  }
  char32_t c = extra == 0 ? b0 : b0 & (0x3F >> extra);
  for (int k = 1; k <= extra; ++k) {
    const unsigned char b = static_cast<unsigned char>(text[*i + k]);
    if ((b & 0xC0) != 0x80) {
      ++*i;
      return U'\uFFFD';
    }
    c = (c << 6) | (b & 0x3F);
  }
  *i += extra + 1;
  return c;
}

}  // namespace

std::string EscapeLatex(absl::string_view text) {
  std::string out;
  for (size_t i = 0; i < text.size();) {
    const size_t begin = i;
    const char32_t c = NextCodePoint(text, &i);
    if (c >= 0x80) {
      if (absl::string_view tex = LatexForCodePoint(c); !tex.empty()) {
        absl::StrAppend(&out, tex);
      } else if (c >= 0xC0 && c <= 0xFF && c != 0xD7 && c != 0xF7) {
        // Latin-1 letters: pdflatex's UTF-8 input has them.
        absl::StrAppend(&out, text.substr(begin, i - begin));
      } else {
        out += '?';  // Anything else would stop pdflatex ("Unicode character ... not set up").
      }
      continue;
    }
    const char ch = static_cast<char>(c);
    switch (ch) {
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += ch;
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '<':
        out += "\\textless{}";
        break;
      case '>':
        out += "\\textgreater{}";
        break;
      case '|':
        out += "\\textbar{}";
        break;
      case '\n':
      case '\r':
        out += ' ';
        break;
      default:
        out += ch;
    }
  }
  return out;
}

namespace {

// Layout of a LaTeX table so that it fits the line by design. Widths are estimates in points
// at \small (9 pt Computer Modern), made from the printed text glyph by glyph (TextPt), each
// class at or above its widest member, so an estimate errs on the wide side.
constexpr double kGlyphPt = 5.0;  // Digits (4.6 pt) and most lower-case letters.
constexpr double kBoldFactor = 1.12;
constexpr double kColumnSepPt = 4.0;  // \tabcolsep in every table.
// The narrowest \linewidth the tables are made for: the standard article class (10 pt, one
// column, letter or A4), 345 pt.
constexpr double kLineWidthPt = 345.0;
// Headers longer than this wrap onto lines of at most this many glyphs (a longer word stays
// whole).
constexpr size_t kHeaderLineGlyphs = 12;

size_t Glyphs(absl::string_view text) {
  size_t n = 0;
  for (unsigned char c : text) n += (c & 0xC0) != 0x80;
  return n;
}

// Estimated width of `text` at \small, in points (see kGlyphPt).
double TextPt(absl::string_view text) {
  double w = 0;
  for (unsigned char c : text) {
    if ((c & 0xC0) == 0x80) continue;  // A UTF-8 continuation byte.
    if (c >= 0x80) {
      w += 7.0;  // Greek capitals, math symbols.
    } else if (c == ' ') {
      w += 3.2;
    } else if (std::strchr(".,:;'!il", c) != nullptr) {
      w += 2.8;
    } else if (std::strchr("()[]tfrIJ", c) != nullptr) {
      w += 3.8;
    } else if ((c >= 'A' && c <= 'Z') || std::strchr("mw%@", c) != nullptr) {
      w += c == 'M' || c == 'W' || c == 'm' ? 8.6 : 7.2;
    } else {
      w += kGlyphPt;
    }
  }
  return w;
}

std::vector<std::string> WrapHeader(const std::string& header) {
  std::vector<std::string> lines;
  for (absl::string_view word : absl::StrSplit(header, ' ', absl::SkipEmpty())) {
    if (!lines.empty() && Glyphs(lines.back()) + 1 + Glyphs(word) <= kHeaderLineGlyphs) {
      absl::StrAppend(&lines.back(), " ", word);
    } else {
      lines.emplace_back(word);
    }
  }
  if (lines.empty()) lines.emplace_back();
  return lines;
}

std::string LatexHeader(const Column& column) {
  std::vector<std::string> lines = WrapHeader(column.header);
  if (lines.size() == 1) return EscapeLatex(lines[0]);
  for (std::string& line : lines) line = EscapeLatex(line);
  return absl::StrCat("\\begin{tabular}[b]{@{}", std::string(1, LatexAlign(column.align)),
                      "@{}}", absl::StrJoin(lines, " \\\\ "), "\\end{tabular}");
}

double ColumnWidth(const Table& table, size_t c) {
  double w = 0;
  for (const std::string& line : WrapHeader(table.columns[c].header)) {
    w = std::max(w, TextPt(line));
  }
  for (const Row& row : table.rows) {
    const Cell& cell = row.cells[c];
    w = std::max(w, TextPt(FormatCell(cell)) * (cell.emphasis ? kBoldFactor : 1));
  }
  return w + 2 * kColumnSepPt;
}

// A run of columns printed together: one column group, or one ungrouped column.
struct ColumnUnit {
  size_t first = 0, span = 1;
  std::string label;
};

std::vector<ColumnUnit> Units(const Table& table) {
  std::vector<ColumnUnit> units;
  size_t first = 0;
  for (const ColumnGroup& g : table.groups) {
    if (g.label.empty()) {
      for (int k = 0; k < g.span; ++k) units.push_back({first + k, 1, ""});
    } else {
      units.push_back({first, static_cast<size_t>(g.span), g.label});
    }
    first += g.span;
  }
  for (; first < table.columns.size(); ++first) units.push_back({first, 1, ""});
  return units;
}

double UnitWidth(const Table& table, const ColumnUnit& unit) {
  double w = 0;
  for (size_t c = unit.first; c < unit.first + unit.span; ++c) w += ColumnWidth(table, c);
  return std::max(w, TextPt(unit.label) + 2 * kColumnSepPt);
}

// Widths (pt, cell text) of the left-aligned text columns of `units` that must wrap for the
// units to fit the line: the widest are capped at a common width, never below their longest
// word (nor 60 pt), so numbers are never wrapped. Empty when the units fit as they are.
std::map<size_t, double> WrapWidths(const Table& table, const std::vector<ColumnUnit>& units) {
  double total = 0;
  for (const ColumnUnit& u : units) total += UnitWidth(table, u);
  std::map<size_t, double> wraps;
  if (total <= kLineWidthPt) return wraps;
  struct Wrappable {
    size_t column;
    double natural, least;
  };
  std::vector<Wrappable> candidates;
  double fixed = 0;
  for (const ColumnUnit& u : units) {
    double unit_natural = 0;
    for (size_t c = u.first; c < u.first + u.span; ++c) {
      const double natural = ColumnWidth(table, c);
      unit_natural += natural;
      bool text = table.columns[c].align == Align::kLeft;
      double word = 0;
      for (const Row& row : table.rows) {
        text &= row.cells[c].kind == Cell::Kind::kText || row.cells[c].kind == Cell::Kind::kEmpty;
        for (absl::string_view w : absl::StrSplit(row.cells[c].text, absl::ByAnyChar(" /_-"))) {
          word = std::max(word, TextPt(w) + kGlyphPt);  // With the break character.
        }
      }
      const double least = std::max(word, 48.0) + 2 * kColumnSepPt;
      if (text && natural > least) {
        candidates.push_back({c, natural, least});
      } else {
        fixed += natural;
      }
    }
    fixed += UnitWidth(table, u) - unit_natural;  // A group label wider than its columns.
  }
  if (candidates.empty()) return wraps;
  // The largest common cap that fits, found by bisection over [0, widest].
  auto width_at = [&](double cap) {
    double w = fixed;
    for (const Wrappable& c : candidates) w += std::min(c.natural, std::max(cap, c.least));
    return w;
  };
  double lo = 0, hi = 0;
  for (const Wrappable& c : candidates) hi = std::max(hi, c.natural);
  for (int k = 0; k < 40; ++k) {
    const double mid = (lo + hi) / 2;
    (width_at(mid) <= kLineWidthPt ? lo : hi) = mid;
  }
  for (const Wrappable& c : candidates) {
    const double w = std::max(lo, c.least);
    if (w < c.natural) wraps[c.column] = std::floor(w - 2 * kColumnSepPt);
  }
  return wraps;
}

// The width of a tabular of `units` once its text columns wrap (WrapWidths).
double FittedWidth(const Table& table, const std::vector<ColumnUnit>& units) {
  const std::map<size_t, double> wraps = WrapWidths(table, units);
  double total = 0;
  for (const ColumnUnit& u : units) {
    total += UnitWidth(table, u);
    for (size_t c = u.first; c < u.first + u.span; ++c) {
      if (auto w = wraps.find(c); w != wraps.end()) {
        total -= ColumnWidth(table, c) - (w->second + 2 * kColumnSepPt);
      }
    }
  }
  return total;
}

// Estimated height (pt) of the tallest cell of `row` once the columns in `wraps` wrap: a line is
// 11 pt at \small, and a wrapped cell needs as many lines as its words fill at its width
// (breaking after / _ and - too, as AppendTabular allows).
double RowHeightPt(const Row& row, const std::map<size_t, double>& wraps) {
  constexpr double kLinePt = 11.0;
  size_t lines = 1;
  for (const auto& [column, width] : wraps) {
    size_t n = 1;
    double used = 0;
    const std::string& text = FormatCell(row.cells[column]);
    size_t start = 0;
    for (size_t i = 0; i <= text.size(); ++i) {
      if (i < text.size() && !std::strchr(" /_-", text[i])) continue;
      const size_t end = i < text.size() && text[i] != ' ' ? i + 1 : i;  // Keep the break char.
      const double word = TextPt(absl::string_view(text).substr(start, end - start));
      const double gap = used > 0 && start > 0 && text[start - 1] == ' ' ? TextPt(" ") : 0;
      if (used > 0 && used + gap + word > width) {
        ++n;
        used = word;
      } else {
        used += gap + word;
      }
      start = i + 1;
    }
    lines = std::max(lines, n);
  }
  return lines * kLinePt;
}

// One tabular of the given units (the row-naming units, then a share of the others) over rows
// [first_row, end_row).
void AppendTabular(const Table& table, const std::vector<ColumnUnit>& units, size_t first_row,
                   size_t end_row, std::string* out) {
  const std::map<size_t, double> wraps = WrapWidths(table, units);
  std::string spec;
  bool any_group = false;
  for (const ColumnUnit& u : units) {
    for (size_t c = u.first; c < u.first + u.span; ++c) spec += LatexAlign(table.columns[c].align);
    any_group |= !u.label.empty();
  }
  absl::StrAppend(out, "  \\begin{tabular}{", spec, "}\n    \\toprule\n");
  if (any_group) {
    std::vector<std::string> cells;
    std::vector<std::string> cmidrules;
    size_t first = 1;
    for (const ColumnUnit& u : units) {
      if (u.label.empty()) {
        for (size_t k = 0; k < u.span; ++k) cells.push_back("");
      } else {
        cells.push_back(
            absl::StrCat("\\multicolumn{", u.span, "}{c}{", EscapeLatex(u.label), "}"));
        cmidrules.push_back(absl::StrCat("\\cmidrule(lr){", first, "-", first + u.span - 1, "}"));
      }
      first += u.span;
    }
    absl::StrAppend(out, "    ", absl::StrJoin(cells, " & "), " \\\\\n");
    absl::StrAppend(out, "    ", absl::StrJoin(cmidrules, " "), "\n");
  }
  std::vector<std::string> headers;
  for (const ColumnUnit& u : units) {
    for (size_t c = u.first; c < u.first + u.span; ++c) {
      headers.push_back(LatexHeader(table.columns[c]));
    }
  }
  absl::StrAppend(out, "    ", absl::StrJoin(headers, " & "), " \\\\\n    \\midrule\n");
  for (size_t r = first_row; r < end_row; ++r) {
    const Row& row = table.rows[r];
    if (row.rule_before && r > first_row) *out += "    \\midrule\n";
    std::vector<std::string> cells;
    for (const ColumnUnit& u : units) {
      for (size_t c = u.first; c < u.first + u.span; ++c) {
        std::string cell = LatexCell(row.cells[c]);
        if (auto w = wraps.find(c); w != wraps.end() && !cell.empty()) {
          // Paths and identifiers may break after / _ and -, as WrapWidths assumed.
          cell = absl::StrReplaceAll(cell, {{"/", "/\\allowbreak{}"},
                                            {"\\_", "\\_\\allowbreak{}"},
                                            {"-", "-\\allowbreak{}"}});
          cell = absl::StrCat("\\parbox[t]{", w->second, "pt}{\\raggedright ", cell, "}");
        }
        cells.push_back(std::move(cell));
      }
    }
    absl::StrAppend(out, "    ", absl::StrJoin(cells, " & "), " \\\\\n");
  }
  *out += "    \\bottomrule\n  \\end{tabular}\n";
}

// The table's rows as runs [first, end) that each fit a float with `caption`, the tallest of
// `parts`' headers and rows (their text columns wrapped), and, for the last run, the notes.
// One run when the whole table fits.
std::vector<std::pair<size_t, size_t>> RowRuns(const Table& table,
                                               const std::vector<std::vector<ColumnUnit>>& parts,
                                               const std::string& caption) {
  constexpr double kTextHeightPt = 550.0;
  constexpr double kMarginPt = 24.0;  // The estimates' error, and \\midrule between row groups.
  std::vector<double> heights(table.rows.size(), 0.0);
  double header = 0;
  for (const std::vector<ColumnUnit>& part : parts) {
    const std::map<size_t, double> wraps = WrapWidths(table, part);
    for (size_t r = 0; r < table.rows.size(); ++r) {
      heights[r] = std::max(heights[r], RowHeightPt(table.rows[r], wraps));
    }
    bool grouped = false;
    for (const ColumnUnit& u : part) {
      grouped |= !u.label.empty();
      for (size_t c = u.first; c < u.first + u.span; ++c) {
        header = std::max(header, 11.0 * WrapHeader(table.columns[c].header).size() +
                                      (grouped ? 14.0 : 0.0));
      }
    }
  }
  // The caption is set at 10 pt (12 pt lines) across the line, 10 pt below the float's top.
  const double caption_pt = 10.0 + 12.0 * std::ceil(TextPt(caption) * 1.1 / kLineWidthPt);
  double notes_pt = 0;
  for (const std::string& note : table.notes) {
    notes_pt += 4.0 + 10.0 * std::ceil(TextPt(note) * 0.9 / kLineWidthPt);
  }
  const double budget = kTextHeightPt - kMarginPt - caption_pt - header - 12.0;  // 12: rules.
  double total = 0;
  for (double h : heights) total += h;
  std::vector<std::pair<size_t, size_t>> runs;
  if (total <= budget - notes_pt) {
    runs.emplace_back(0, table.rows.size());
    return runs;
  }
  size_t first = 0;
  double used = 0;
  for (size_t r = 0; r < table.rows.size(); ++r) {
    if (r > first && used + heights[r] > budget) {
      runs.emplace_back(first, r);
      first = r;
      used = 0;
    }
    used += heights[r];
  }
  // The last run carries the notes: when they do not fit beside its rows, its tail moves on.
  size_t end = table.rows.size();
  while (end - first > 1 && used > budget - notes_pt) used -= heights[--end];
  runs.emplace_back(first, end);
  if (end < table.rows.size()) runs.emplace_back(end, table.rows.size());
  return runs;
}

}  // namespace

absl::StatusOr<std::string> RenderLatex(const Table& table) {
  absl::Status status = ValidateTable(table);
  if (!status.ok()) return status;
  const std::string head = "\\begin{table}[htbp]\n  \\centering\n  \\small\n"
                           "  \\setlength{\\tabcolsep}{4pt}\n";
  std::string out = head;
  // The provenance is part of the caption, so it is printed wherever the table is.
  std::string caption = EscapeLatex(table.title);
  if (!table.provenance.empty()) {
    caption = absl::StrCat("\\textbf{", EscapeLatex(table.provenance), "}",
                           table.title.empty() ? "" : ": ", caption);
  }
  const bool captioned = !table.title.empty() || !table.provenance.empty();
  if (captioned) absl::StrAppend(&out, "  \\caption{", caption, "}\n");
  if (!table.label.empty()) absl::StrAppend(&out, "  \\label{", table.label, "}\n");
  // A table wider than the line is split into parts stacked in the same float, each repeating
  // the columns that name the rows (the leading ungrouped left-aligned ones, else the first);
  // a column group is never split.
  const std::vector<ColumnUnit> units = Units(table);
  size_t keys = 0;
  while (keys < units.size() && units[keys].label.empty() &&
         table.columns[units[keys].first].align == Align::kLeft) {
    ++keys;
  }
  if (keys == 0 || keys == units.size()) keys = std::min<size_t>(1, units.size());
  std::vector<std::vector<ColumnUnit>> parts;
  if (keys == units.size() || FittedWidth(table, units) <= kLineWidthPt + 0.5) {
    parts.push_back(units);
  } else {
    const std::vector<ColumnUnit> key_units(units.begin(), units.begin() + keys);
    for (size_t k = keys; k < units.size(); ++k) {
      if (!parts.empty() && parts.back().size() > keys) {
        std::vector<ColumnUnit> wider = parts.back();
        wider.push_back(units[k]);
        if (FittedWidth(table, wider) <= kLineWidthPt + 0.5) {
          parts.back() = std::move(wider);
          continue;
        }
      }
      parts.push_back(key_units);
      parts.back().push_back(units[k]);
    }
    // As many parts, with the units shared out evenly (4 groups as 2 + 2, not 3 + 1), when
    // that fits too.
    const size_t rest = units.size() - keys, per_part = (rest + parts.size() - 1) / parts.size();
    std::vector<std::vector<ColumnUnit>> even;
    for (size_t k = keys; k < units.size(); ++k) {
      if ((k - keys) % per_part == 0) even.push_back(key_units);
      even.back().push_back(units[k]);
    }
    bool fits = even.size() == parts.size();
    for (const auto& part : even) fits = fits && FittedWidth(table, part) <= kLineWidthPt + 0.5;
    if (fits) parts = std::move(even);
  }
  // A float cannot break across pages (\\textheight is 550 pt), so rows that would make one
  // taller are split into runs of rows, each part's runs in floats of their own, captioned
  // "(continued)". A run's budget leaves room for the caption, the header, the rules and, in
  // the last run, the notes.
  const std::vector<std::pair<size_t, size_t>> runs = RowRuns(table, parts, caption);
  // Stacked parts taller than a page (a row is about 11 pt at \\small) go to floats of their
  // own as well.
  const double part_height = (table.rows.size() + 4) * 11.0;
  const bool own_floats =
      runs.size() > 1 || (parts.size() > 1 && parts.size() * part_height > 450);
  const size_t blocks = parts.size() * runs.size();
  for (size_t b = 0; b < blocks; ++b) {
    const size_t p = b / runs.size();
    if (b > 0 && own_floats) {
      out += "\\end{table}\n\n";
      out += head;
      if (captioned) {
        // Not \\caption: that would number it as a table of its own (and \\caption* needs a
        // package).
        absl::StrAppend(&out, "  {", caption, " (continued, part ", b + 1, " of ", blocks,
                        ")\\par}\\medskip\n");
      }
    } else if (b > 0) {
      out += "  \\par\\medskip\n";
    }
    const auto& [first_row, end_row] = runs[b % runs.size()];
    AppendTabular(table, parts[p], first_row, end_row, &out);
  }
  for (const std::string& note : table.notes) {
    absl::StrAppend(&out, "  \\par\\smallskip{\\footnotesize ", EscapeLatex(note), "}\n");
  }
  out += "\\end{table}\n";
  return out;
}

}  // namespace scoring
}  // namespace uavfarm
