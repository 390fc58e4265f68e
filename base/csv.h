// CSV as RFC 4180 writes it, for every CSV the farm produces (report tables, evaluator
// accuracy): a field is quoted when it holds a comma, a double quote, CR or LF, and a quote
// inside a quoted field is doubled. Any other field, the empty one included, goes as it is,
// so plain numbers and names stay unquoted.
#ifndef UAVFARM_BASE_CSV_H_
#define UAVFARM_BASE_CSV_H_

#include <string>

#include "absl/strings/string_view.h"

namespace uavfarm::base {

// `field` as one CSV field, quoted only when RFC 4180 requires it.
std::string CsvField(absl::string_view field);

}  // namespace uavfarm::base

#endif  // UAVFARM_BASE_CSV_H_
