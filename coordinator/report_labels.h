// The words and names the report's tables and figures share: what a synthetic run's artifacts
// say about where their numbers come from, complexity level names, and file-stem slugs.
//
// Internal to the report (report.h is the contract); split out so every part of the report
// labels a synthetic run, a complexity level or a file the same way.
#ifndef UAVFARM_COORDINATOR_REPORT_LABELS_H_
#define UAVFARM_COORDINATOR_REPORT_LABELS_H_

#include <string>

#include "uavfarm/v1/farm.pb.h"

namespace uavfarm::coordinator::report_internal {

// What a synthetic run's tables say where they are read (scoring::Table::provenance).
inline constexpr char kSyntheticTableProvenance[] = "SYNTHETIC LLM";

// The note under every table and figure of a synthetic run that shows LLM time.
inline constexpr char kModelledLatencyNote[] =
    "LLM time is modelled: the synthetic provider's latency model (docs/synthetic-llm.md), not "
    "a measurement.";

// The complexity levels in the order the tables and figures show them.
inline constexpr v1::Complexity kComplexityLevels[] = {
    v1::COMPLEXITY_LOW, v1::COMPLEXITY_MEDIUM, v1::COMPLEXITY_HIGH, v1::COMPLEXITY_VERY_HIGH};

// "Low", "Medium", "High", "Very High"; "" for an unlabelled task.
const char* ComplexityLabel(v1::Complexity c);

// `s` with every character that is not a letter or digit replaced by '-', for file stems.
std::string Slug(const std::string& s);

}  // namespace uavfarm::coordinator::report_internal

#endif  // UAVFARM_COORDINATOR_REPORT_LABELS_H_
