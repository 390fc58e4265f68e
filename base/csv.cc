#include "base/csv.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"

namespace uavfarm::base {

std::string CsvField(absl::string_view field) {
  if (field.find_first_of(",\"\r\n") == absl::string_view::npos) return std::string(field);
  return absl::StrCat("\"", absl::StrReplaceAll(field, {{"\"", "\"\""}}), "\"");
}

}  // namespace uavfarm::base
