#include "coordinator/report_labels.h"

#include <cctype>

namespace uavfarm::coordinator::report_internal {

const char* ComplexityLabel(v1::Complexity c) {
  switch (c) {
    case v1::COMPLEXITY_LOW: return "Low";
    case v1::COMPLEXITY_MEDIUM: return "Medium";
    case v1::COMPLEXITY_HIGH: return "High";
    case v1::COMPLEXITY_VERY_HIGH: return "Very High";
    default: return "";
  }
}

std::string Slug(const std::string& s) {
  std::string out;
  for (char ch : s) out.push_back(std::isalnum(static_cast<unsigned char>(ch)) ? ch : '-');
  return out;
}

}  // namespace uavfarm::coordinator::report_internal
