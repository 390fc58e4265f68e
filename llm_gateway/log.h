// Gateway log: the gateway's events in the farm's log (base/log.h, component "gateway"), unless
// a gateway sink is installed (tests capture the lines; the embedded farm keeps them in the
// run's gateway.log).
//
// Contract: callers never pass secrets (API keys, bearer tokens); the gateway logs profile,
// sweep, a cache-key prefix, status and timings only.
#ifndef UAVFARM_LLM_GATEWAY_LOG_H_
#define UAVFARM_LLM_GATEWAY_LOG_H_

#include <functional>
#include <string>

#include "absl/strings/string_view.h"
#include "base/log.h"

namespace uavfarm::gateway {

using LogSink = std::function<void(absl::string_view line)>;

// Replaces the sink (nullptr restores the farm's log). Returns the previous sink. An installed
// sink receives every line whatever its level, with the tag appended (see LogLine).
LogSink SetLogSink(LogSink sink);

// One event (a line of "what key=value ..."). With a sink installed, the sink gets the line
// followed by " <tag>" of the ScopedLogTag active on the calling thread, if any; otherwise it
// goes to the farm's log at `level`, the tag as a field. Per-call lines are verbose, failures
// warnings.
void LogLine(base::LogLevel level, absl::string_view line);
inline void LogLine(absl::string_view line) { LogLine(base::LogLevel::kInfo, line); }

// While alive, every LogLine of this thread ends with " <tag>" (e.g. "request_id=req_..."),
// so the lines of one HTTP request can be found by the id its reply carries. Nests: the
// innermost tag wins and the previous one is restored on destruction.
class ScopedLogTag {
 public:
  explicit ScopedLogTag(std::string tag);
  ~ScopedLogTag();
  ScopedLogTag(const ScopedLogTag&) = delete;
  ScopedLogTag& operator=(const ScopedLogTag&) = delete;

 private:
  std::string previous_;
};

}  // namespace uavfarm::gateway

#endif  // UAVFARM_LLM_GATEWAY_LOG_H_
