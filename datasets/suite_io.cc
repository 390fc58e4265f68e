#include "datasets/suite_io.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/file.h"
#include "base/textproto.h"
#include "base/utf8.h"
#include "datasets/clgsce.h"
#include "google/protobuf/text_format.h"

namespace uavfarm::datasets {
namespace {

bool Finite(const v1::Action& a) {
  return std::isfinite(a.dx()) && std::isfinite(a.dy()) && std::isfinite(a.dz()) &&
         std::isfinite(a.dyaw());
}

}  // namespace

absl::Status CheckUtf8Text(absl::string_view text, absl::string_view file) {
  const size_t bad = base::FirstInvalidUtf8(text);
  if (bad == absl::string_view::npos) return absl::OkStatus();
  const absl::string_view before = text.substr(0, bad);
  const size_t newline = before.rfind('\n');
  const size_t line_start = newline == absl::string_view::npos ? 0 : newline + 1;
  const size_t column = bad - line_start + 1;
  const size_t line = 1 + static_cast<size_t>(std::count(before.begin(), before.end(), '\n'));
  return absl::InvalidArgumentError(absl::StrFormat(
      "%s:%d: byte 0x%02X at offset %d (column %d) is not UTF-8; task files must be UTF-8 text",
      file, line, static_cast<unsigned char>(text[bad]), bad + 1, column));
}

absl::Status ValidateSuite(const v1::Suite& suite) {
  if (suite.name().empty()) return absl::InvalidArgumentError("suite has no name");
  if (suite.tasks().empty()) {
    return absl::InvalidArgumentError(absl::StrCat("suite '", suite.name(), "' has no tasks"));
  }
  std::set<std::string> ids;
  for (int i = 0; i < suite.tasks_size(); ++i) {
    const v1::Task& t = suite.tasks(i);
    const std::string where = absl::StrCat("suite '", suite.name(), "' task #", i + 1);
    if (t.id().empty()) return absl::InvalidArgumentError(absl::StrCat(where, ": empty id"));
    if (!ids.insert(t.id()).second) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": duplicate id '", t.id(), "'"));
    }
    if (t.text().empty()) {
      return absl::InvalidArgumentError(absl::StrCat(where, " ('", t.id(), "'): empty text"));
    }
    if (!base::IsValidUtf8(t.text())) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, " ('", t.id(), "'): text is not UTF-8"));
    }
    for (int k = 0; k < t.ground_truth_size(); ++k) {
      if (!Finite(t.ground_truth(k))) {
        return absl::InvalidArgumentError(absl::StrCat(where, " ('", t.id(), "'): ground truth ",
                                                       k + 1, " is not finite"));
      }
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<v1::Suite> ParseNativeSuite(const std::string& text, const std::string& file) {
  if (absl::Status s = CheckUtf8Text(text, file); !s.ok()) return s;
  v1::Suite suite;
  if (absl::Status s = base::ParseTextProto(text, file, &suite); !s.ok()) return s;
  if (absl::Status s = ValidateSuite(suite); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(file, ": ", s.message()));
  }
  return suite;
}

absl::StatusOr<v1::Suite> ReadNativeSuite(const std::string& path) {
  absl::StatusOr<std::string> text = base::ReadFile(path);
  if (!text.ok()) return text.status();
  return ParseNativeSuite(*text, path);
}

absl::Status WriteNativeSuite(const v1::Suite& suite, const std::string& path) {
  if (absl::Status s = ValidateSuite(suite); !s.ok()) return s;
  std::string text;
  google::protobuf::TextFormat::Printer printer;
  if (!printer.PrintToString(suite, &text)) {
    return absl::InternalError("cannot render suite as text format");
  }
  return base::WriteFileAtomically(
      path, absl::StrCat("# proto-file: protos/uavfarm/v1/task.proto\n"
                         "# proto-message: uavfarm.v1.Suite\n",
                         text));
}

absl::StatusOr<v1::Suite> LoadSuite(const v1::SuiteRef& ref) {
  switch (ref.source_case()) {
    case v1::SuiteRef::kClgsce:
      return LoadClgsceSuite(ref.clgsce().directory(), ref.clgsce().set());
    case v1::SuiteRef::kNativePath:
      return ReadNativeSuite(ref.native_path());
    case v1::SuiteRef::SOURCE_NOT_SET:
      break;
  }
  return absl::InvalidArgumentError("suite reference names neither a CLGSCE directory nor a file");
}

}  // namespace uavfarm::datasets
