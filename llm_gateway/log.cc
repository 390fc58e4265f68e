#include "llm_gateway/log.h"

#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"

namespace uavfarm::gateway {
namespace {

absl::Mutex& SinkMutex() {
  static absl::Mutex* mu = new absl::Mutex;
  return *mu;
}

LogSink& Sink() {
  static LogSink* sink = new LogSink;
  return *sink;
}

thread_local std::string current_tag;

}  // namespace

ScopedLogTag::ScopedLogTag(std::string tag) : previous_(std::move(current_tag)) {
  current_tag = std::move(tag);
}

ScopedLogTag::~ScopedLogTag() { current_tag = std::move(previous_); }

LogSink SetLogSink(LogSink sink) {
  absl::MutexLock lock(&SinkMutex());
  LogSink previous = std::move(Sink());
  Sink() = std::move(sink);
  return previous;
}

void LogLine(base::LogLevel level, absl::string_view text) {
  {
    absl::MutexLock lock(&SinkMutex());
    if (Sink()) {
      if (current_tag.empty()) {
        Sink()(text);
      } else {
        Sink()(absl::StrCat(text, " ", current_tag));
      }
      return;
    }
  }
  if (!base::LogEnabled(level)) return;
  std::vector<base::LogField> fields;
  // A tag is "key=value"; anything else is kept whole under "tag".
  if (const size_t eq = current_tag.find('='); eq != std::string::npos && eq > 0) {
    fields.emplace_back(absl::string_view(current_tag).substr(0, eq),
                        absl::string_view(current_tag).substr(eq + 1));
  } else if (!current_tag.empty()) {
    fields.emplace_back("tag", current_tag);
  }
  base::Log(level, "gateway", text, std::move(fields));
}

}  // namespace uavfarm::gateway
