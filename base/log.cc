#include "base/log.h"

#include <atomic>
#include <cmath>
#include <utility>

#include "absl/flags/flag.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "nlohmann/json.hpp"

namespace uavfarm::base {

// Abseil flag support for the two types (found by argument-dependent lookup).
bool AbslParseFlag(absl::string_view text, LogLevel* level, std::string* error) {
  const std::string name = absl::AsciiStrToLower(text);
  if (name == "error") {
    *level = LogLevel::kError;
  } else if (name == "warning" || name == "warn") {
    *level = LogLevel::kWarning;
  } else if (name == "info") {
    *level = LogLevel::kInfo;
  } else if (name == "verbose" || name == "debug") {
    *level = LogLevel::kVerbose;
  } else {
    *error = "a log level is error, warning, info or verbose";
    return false;
  }
  return true;
}

std::string AbslUnparseFlag(LogLevel level) { return std::string(LogLevelName(level)); }

bool AbslParseFlag(absl::string_view text, LogFormat* format, std::string* error) {
  if (text == "text") {
    *format = LogFormat::kText;
  } else if (text == "json") {
    *format = LogFormat::kJson;
  } else {
    *error = "a log format is text or json";
    return false;
  }
  return true;
}

std::string AbslUnparseFlag(LogFormat format) {
  return format == LogFormat::kJson ? "json" : "text";
}

}  // namespace uavfarm::base

ABSL_FLAG(uavfarm::base::LogFormat, log_format, uavfarm::base::LogFormat::kText,
          "Log lines on stderr: text (UTC time, level, component, message, key=value fields) or "
          "json (one JSON object per line)");
ABSL_FLAG(uavfarm::base::LogLevel, log_level, uavfarm::base::LogLevel::kInfo,
          "The least severe log events written: error, warning, info or verbose (per-episode "
          "and per-call events)");

namespace uavfarm::base {
namespace {

std::atomic<int> current_level{static_cast<int>(LogLevel::kInfo)};
std::atomic<int> current_format{static_cast<int>(LogFormat::kText)};

// Everything the writers share, behind one lock.
struct Output {
  absl::Mutex mu;
  LogSink sink ABSL_GUARDED_BY(mu);
  FILE* status_out ABSL_GUARDED_BY(mu) = nullptr;  // where a status line is shown, or nullptr
  std::string status_line ABSL_GUARDED_BY(mu);
};

Output& TheOutput() {
  static Output* output = new Output;
  return *output;
}

bool IsCredentialKey(absl::string_view key) {
  const std::string k = absl::AsciiStrToLower(key);
  for (absl::string_view word :
       {"api_key", "apikey", "authorization", "auth_token", "bearer", "password", "secret"}) {
    if (absl::StrContains(k, word)) return true;
  }
  return k == "token" || absl::EndsWith(k, "_token");
}

std::string TextValue(const LogField& field) {
  if (IsCredentialKey(field.key())) return "[redacted]";
  struct Visitor {
    std::string operator()(const std::string& s) const {
      const bool plain = !s.empty() && s.find_first_of(" \"=\t\n\r\\") == std::string::npos;
      return plain ? s : nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    }
    std::string operator()(int64_t v) const { return absl::StrCat(v); }
    std::string operator()(double v) const { return absl::StrCat(v); }
    std::string operator()(bool v) const { return v ? "true" : "false"; }
  };
  return std::visit(Visitor{}, field.value());
}

nlohmann::json JsonValue(const LogField& field) {
  if (IsCredentialKey(field.key())) return "[redacted]";
  struct Visitor {
    nlohmann::json operator()(const std::string& s) const { return s; }
    nlohmann::json operator()(int64_t v) const { return v; }
    nlohmann::json operator()(double v) const {
      return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(absl::StrCat(v));
    }
    nlohmann::json operator()(bool v) const { return v; }
  };
  return std::visit(Visitor{}, field.value());
}

std::string Timestamp(absl::Time time) {
  return absl::FormatTime("%Y-%m-%dT%H:%M:%E3SZ", time, absl::UTCTimeZone());
}

// Writes `line` and a newline to stderr, around the status line if one is shown there.
void WriteToStderr(Output& out, absl::string_view line) ABSL_EXCLUSIVE_LOCKS_REQUIRED(out.mu) {
  const bool around_status = out.status_out == stderr;
  std::string text;
  if (around_status) text = "\r\033[K";
  absl::StrAppend(&text, line, "\n");
  if (around_status) absl::StrAppend(&text, out.status_line, "\033[K");
  std::fwrite(text.data(), 1, text.size(), stderr);
  std::fflush(stderr);
}

void Emit(LogRecord record) {
  const std::string line = FormatLogRecord(record, GetLogFormat());
  Output& out = TheOutput();
  absl::MutexLock lock(&out.mu);
  if (out.sink) {
    out.sink(record, line);
    return;
  }
  WriteToStderr(out, line);
}

}  // namespace

absl::string_view LogLevelName(LogLevel level) {
  switch (level) {
    case LogLevel::kError:
      return "error";
    case LogLevel::kWarning:
      return "warning";
    case LogLevel::kInfo:
      return "info";
    case LogLevel::kVerbose:
      return "verbose";
  }
  return "info";
}

std::string FormatLogRecord(const LogRecord& record, LogFormat format) {
  if (format == LogFormat::kJson) {
    nlohmann::json j = nlohmann::json::object();
    for (const LogField& f : record.fields) j[f.key()] = JsonValue(f);
    // The fixed keys win over a field of the same name.
    j["ts"] = Timestamp(record.time);
    j["level"] = LogLevelName(record.level);
    j["component"] = record.component;
    j["msg"] = record.message;
    // A message holding bytes that are not UTF-8 still makes a valid line.
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  std::string line = absl::StrCat(Timestamp(record.time), " ",
                                   absl::AsciiStrToUpper(LogLevelName(record.level)), " ",
                                   record.component, ": ",
                                   absl::StrReplaceAll(record.message, {{"\n", "\\n"}}));
  for (const LogField& f : record.fields) absl::StrAppend(&line, " ", f.key(), "=", TextValue(f));
  return line;
}

bool LogEnabled(LogLevel level) {
  return static_cast<int>(level) <= current_level.load(std::memory_order_relaxed);
}

void Log(LogLevel level, absl::string_view component, absl::string_view message,
         std::initializer_list<LogField> fields) {
  if (!LogEnabled(level)) return;
  Log(level, component, message, std::vector<LogField>(fields));
}

void Log(LogLevel level, absl::string_view component, absl::string_view message,
         std::vector<LogField> fields) {
  if (!LogEnabled(level)) return;
  LogRecord record;
  record.time = absl::Now();
  record.level = level;
  record.component = std::string(component);
  record.message = std::string(message);
  record.fields = std::move(fields);
  Emit(std::move(record));
}

LogSink SetLogSink(LogSink sink) {
  Output& out = TheOutput();
  absl::MutexLock lock(&out.mu);
  LogSink previous = std::move(out.sink);
  out.sink = std::move(sink);
  return previous;
}

void SetLogLevel(LogLevel level) { current_level = static_cast<int>(level); }
void SetLogFormat(LogFormat format) { current_format = static_cast<int>(format); }
LogLevel GetLogLevel() { return static_cast<LogLevel>(current_level.load()); }
LogFormat GetLogFormat() { return static_cast<LogFormat>(current_format.load()); }

void InitLogFromFlags() {
  SetLogLevel(absl::GetFlag(FLAGS_log_level));
  SetLogFormat(absl::GetFlag(FLAGS_log_format));
}

void ShowStatusLine(FILE* out, absl::string_view line) {
  Output& o = TheOutput();
  absl::MutexLock lock(&o.mu);
  o.status_out = out;
  o.status_line = std::string(line);
  const std::string text = absl::StrCat("\r", line, "\033[K");
  std::fwrite(text.data(), 1, text.size(), out);
  std::fflush(out);
}

void EndStatusLine(FILE* out, absl::string_view line) {
  Output& o = TheOutput();
  absl::MutexLock lock(&o.mu);
  if (o.status_out == out) {
    o.status_out = nullptr;
    o.status_line.clear();
  }
  const std::string text = absl::StrCat("\r", line, "\033[K\n");
  std::fwrite(text.data(), 1, text.size(), out);
  std::fflush(out);
}

void WriteProgressLine(FILE* out, absl::string_view line) {
  if (out == stderr && GetLogFormat() == LogFormat::kJson) {
    // Progress is not filtered by the level: the command was asked to show it.
    LogRecord record;
    record.time = absl::Now();
    record.level = LogLevel::kInfo;
    record.component = "progress";
    record.message = std::string(line);
    Emit(std::move(record));
    return;
  }
  Output& o = TheOutput();
  absl::MutexLock lock(&o.mu);
  const std::string text = absl::StrCat(line, "\n");
  std::fwrite(text.data(), 1, text.size(), out);
  std::fflush(out);
}

}  // namespace uavfarm::base
