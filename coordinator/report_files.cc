// RenderReport, WriteReportFiles and WriteFileAtomically of report.h: the report's renderings
// and the files they are written to.
#include "coordinator/report.h"

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "base/file.h"
#include "nlohmann/json.hpp"
#include "scoring/render.h"

namespace uavfarm::coordinator {

using scoring::Table;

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
  return base::WriteFileAtomically(path, content);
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
