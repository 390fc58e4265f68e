// The farm's one log: every binary and library writes its diagnostics through here, never to
// stderr directly. A line is one event: UTC time to the millisecond, level, component, message
// and key=value fields, as text or as one JSON object per line (`--log_format=text|json`).
// `--log_level` drops the events below it; per-episode and per-call events are `verbose`, so a
// default run prints only what an operator needs to see.
//
//   text: 2026-12-17T14:28:07.123Z INFO coordinator: listening address=127.0.0.1:7411
//   json: {"ts":"2026-12-17T14:28:07.123Z","level":"info","component":"coordinator",
//          "msg":"listening","address":"127.0.0.1:7411"}
//
// Contract: callers never pass secrets (API keys, bearer tokens, passwords). As a second line of
// defence, the value of a field named like a credential (api_key, authorization, auth_token,
// bearer, password, secret, token) is written as "[redacted]".
//
// Thread-safe: a line is formatted outside the lock and written whole under it, so lines of
// concurrent threads never interleave. Logs are diagnostics only: nothing written here enters a
// result, a report or a journal.
#ifndef UAVFARM_BASE_LOG_H_
#define UAVFARM_BASE_LOG_H_

#include <cstdint>
#include <cstdio>
#include <functional>
#include <initializer_list>
#include <string>
#include <variant>
#include <vector>

#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace uavfarm::base {

// Most severe first: a level shows every event at it or above.
enum class LogLevel { kError = 0, kWarning = 1, kInfo = 2, kVerbose = 3 };
enum class LogFormat { kText, kJson };

// "error", "warning", "info", "verbose".
absl::string_view LogLevelName(LogLevel level);

// The flags' spellings: error|warning|info|verbose (also warn, debug), and text|json.
bool AbslParseFlag(absl::string_view text, LogLevel* level, std::string* error);
std::string AbslUnparseFlag(LogLevel level);
bool AbslParseFlag(absl::string_view text, LogFormat* format, std::string* error);
std::string AbslUnparseFlag(LogFormat format);

// One key=value of an event. Numbers and bools stay typed in JSON.
class LogField {
 public:
  LogField(absl::string_view key, absl::string_view value) : key_(key), value_(std::string(value)) {}
  LogField(absl::string_view key, const char* value) : LogField(key, absl::string_view(value)) {}
  LogField(absl::string_view key, const std::string& value)
      : LogField(key, absl::string_view(value)) {}
  LogField(absl::string_view key, bool value) : key_(key), value_(value) {}
  LogField(absl::string_view key, int value) : key_(key), value_(int64_t{value}) {}
  LogField(absl::string_view key, int64_t value) : key_(key), value_(value) {}
  LogField(absl::string_view key, uint64_t value)
      : key_(key), value_(static_cast<int64_t>(value)) {}
  LogField(absl::string_view key, double value) : key_(key), value_(value) {}

  const std::string& key() const { return key_; }
  const std::variant<std::string, int64_t, double, bool>& value() const { return value_; }

 private:
  std::string key_;
  std::variant<std::string, int64_t, double, bool> value_;
};

struct LogRecord {
  absl::Time time;
  LogLevel level = LogLevel::kInfo;
  std::string component;  // "coordinator", "worker", "gateway", "uavfarm", ...
  std::string message;
  std::vector<LogField> fields;
};

// The line of `record` in `format`, without a newline.
std::string FormatLogRecord(const LogRecord& record, LogFormat format);

// Whether an event at `level` would be written: check it before building costly fields.
bool LogEnabled(LogLevel level);

// Writes one event (if its level is enabled) to the sink, else to stderr.
void Log(LogLevel level, absl::string_view component, absl::string_view message,
         std::initializer_list<LogField> fields = {});
void Log(LogLevel level, absl::string_view component, absl::string_view message,
         std::vector<LogField> fields);

inline void LogError(absl::string_view component, absl::string_view message,
                     std::initializer_list<LogField> fields = {}) {
  Log(LogLevel::kError, component, message, fields);
}
inline void LogWarning(absl::string_view component, absl::string_view message,
                       std::initializer_list<LogField> fields = {}) {
  Log(LogLevel::kWarning, component, message, fields);
}
inline void LogInfo(absl::string_view component, absl::string_view message,
                    std::initializer_list<LogField> fields = {}) {
  Log(LogLevel::kInfo, component, message, fields);
}
inline void LogVerbose(absl::string_view component, absl::string_view message,
                       std::initializer_list<LogField> fields = {}) {
  Log(LogLevel::kVerbose, component, message, fields);
}

// Where lines go instead of stderr (tests capture them; nullptr restores stderr). The sink is
// called under the log's lock, one call per line, with the record and its formatted line.
using LogSink = std::function<void(const LogRecord& record, absl::string_view line)>;
LogSink SetLogSink(LogSink sink);

// Set from the flags by InitLogFromFlags; tests set them directly.
void SetLogLevel(LogLevel level);
void SetLogFormat(LogFormat format);
LogLevel GetLogLevel();
LogFormat GetLogFormat();

// Applies --log_format and --log_level. Every binary's main calls it right after parsing flags.
void InitLogFromFlags();

// A line redrawn in place on a terminal (the CLI's progress bar). While one is shown on stderr,
// a log line first clears it and then draws it again below, so neither garbles the other.
// ShowStatusLine draws (or redraws) `line`; EndStatusLine draws it a last time and ends it
// with a newline. Both write to `out`, under the log's lock.
void ShowStatusLine(FILE* out, absl::string_view line);
void EndStatusLine(FILE* out, absl::string_view line);

// A progress line for a stream that is not a terminal (a pipe, a CI log): plain on `out`, except
// that on stderr in the JSON format it is an info event of component "progress", so that stderr
// stays one JSON object per line.
void WriteProgressLine(FILE* out, absl::string_view line);

}  // namespace uavfarm::base

#endif  // UAVFARM_BASE_LOG_H_
