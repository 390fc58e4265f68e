// Renders a scoring::Table as Markdown, CSV, JSON or LaTeX (booktabs).
//
// All renderers validate the table first (ValidateTable) and print cells with FormatCell, so
// the four outputs carry the same numbers. Per format:
//   - Markdown: bold title line, one header row (grouped columns flattened to
//     "Group / Header"), alignment row, "|" in cells escaped, notes as a bullet list.
//   - CSV (RFC 4180): one header row (flattened like Markdown), then the rows; a field is
//     quoted when it holds a comma, quote, CR or LF, quotes doubled; lines end in CRLF. Title
//     and notes are not part of the data and are left out.
//   - JSON: an object with title, label, columns (header, group), rows (cells with kind, value
//     or lo/hi, format, precision and the formatted text; null for empty cells and for
//     non-finite values) and notes, keys in that order; two-space indent.
//   - LaTeX: a table float with caption and label, a booktabs tabular (\toprule, grouped
//     headers as \multicolumn with \cmidrule, \midrule, \bottomrule) and the notes below it;
//     text is escaped for LaTeX special characters and non-ASCII characters are spelled as
//     LaTeX commands, so pdflatex compiles it unmodified (needs only \usepackage{booktabs}).
//     It fits the standard article's 345 pt line by design, at \small (9 pt): long headers wrap,
//     and a table estimated wider is split into parts stacked in the same float, each repeating
//     the row-naming columns (column groups are never split). A float never exceeds the page
//     (550 pt): parts, or runs of rows, that would are floats of their own, headed
//     "(continued, part k of n)" under the one numbered caption.
//   - Table::provenance leads the Markdown title and the LaTeX caption (bold), is a first
//     "Provenance" column on every CSV record and a "provenance" field in JSON.
// Output is deterministic: the same table gives byte-identical text.
#ifndef UAVFARM_SCORING_RENDER_H_
#define UAVFARM_SCORING_RENDER_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "scoring/table.h"

namespace uavfarm {
namespace scoring {

enum class TableFormat { kMarkdown, kCsv, kJson, kLatex };

// "markdown" (or "md"), "csv", "json", "latex" (or "tex"); anything else is InvalidArgument.
absl::StatusOr<TableFormat> ParseTableFormat(absl::string_view name);

// The usual file extension, without the dot: md, csv, json, tex.
absl::string_view TableFormatExtension(TableFormat format);

absl::StatusOr<std::string> RenderTable(const Table& table, TableFormat format);
absl::StatusOr<std::string> RenderMarkdown(const Table& table);
absl::StatusOr<std::string> RenderCsv(const Table& table);
absl::StatusOr<std::string> RenderJson(const Table& table);
absl::StatusOr<std::string> RenderLatex(const Table& table);

// Escapes LaTeX special characters (\ & % $ # _ { } ~ ^ < > |) for text mode; line breaks
// become spaces. Greek letters, minus, dashes, quotes, ×, ±, ≤, ≥, ° and arrows become LaTeX
// commands, Latin-1 letters stay, any other non-ASCII character becomes "?" (pdflatex would
// stop at it).
std::string EscapeLatex(absl::string_view text);

}  // namespace scoring
}  // namespace uavfarm

#endif  // UAVFARM_SCORING_RENDER_H_
