#include "base/log.h"

#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace uavfarm::base {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::Not;

// Captures every line written while alive, at the given level and format.
class Capture {
 public:
  Capture(LogLevel level, LogFormat format) {
    SetLogLevel(level);
    SetLogFormat(format);
    SetLogSink([this](const LogRecord&, absl::string_view line) {
      absl::MutexLock lock(&mu_);
      lines_.emplace_back(line);
    });
  }
  ~Capture() {
    SetLogSink(nullptr);
    SetLogLevel(LogLevel::kInfo);
    SetLogFormat(LogFormat::kText);
  }
  std::vector<std::string> lines() {
    absl::MutexLock lock(&mu_);
    return lines_;
  }

 private:
  absl::Mutex mu_;
  std::vector<std::string> lines_;
};

TEST(LogTest, TextLineHasUtcTimeLevelComponentMessageAndFields) {
  Capture capture(LogLevel::kInfo, LogFormat::kText);
  LogInfo("coordinator", "episode leased",
          {{"sweep", "3f2a"}, {"episode", "clgsce/basic/3/r1"}, {"iteration", 2},
           {"note", "two words"}});
  ASSERT_EQ(capture.lines().size(), 1u);
  const std::string line = capture.lines()[0];
  EXPECT_THAT(line, MatchesRegex("[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}\\.[0-9]{3}Z "
                                 "INFO coordinator: episode leased sweep=3f2a "
                                 "episode=clgsce/basic/3/r1 iteration=2 note=\"two words\""));
}

TEST(LogTest, TimestampParsesAndIsNow) {
  Capture capture(LogLevel::kInfo, LogFormat::kText);
  const absl::Time before = absl::Now() - absl::Milliseconds(1);
  LogInfo("test", "now");
  const absl::Time after = absl::Now() + absl::Milliseconds(1);
  ASSERT_EQ(capture.lines().size(), 1u);
  const std::string stamp = capture.lines()[0].substr(0, capture.lines()[0].find(' '));
  absl::Time parsed;
  std::string error;
  ASSERT_TRUE(absl::ParseTime("%Y-%m-%dT%H:%M:%E3SZ", stamp, absl::UTCTimeZone(), &parsed, &error))
      << stamp << ": " << error;
  EXPECT_GE(parsed, absl::FromUnixMillis(absl::ToUnixMillis(before)));
  EXPECT_LE(parsed, after);
}

TEST(LogTest, JsonLineIsOneObjectWithTypedFields) {
  Capture capture(LogLevel::kVerbose, LogFormat::kJson);
  LogVerbose("worker", "iteration evaluated",
             {{"sweep", "3f2a"}, {"iteration", 1}, {"completeness", 0.5}, {"verdict_yes", false},
              {"note", "quote \" and\nnewline"}});
  ASSERT_EQ(capture.lines().size(), 1u);
  const std::string line = capture.lines()[0];
  EXPECT_THAT(line, Not(HasSubstr("\n")));
  const nlohmann::json j = nlohmann::json::parse(line);
  EXPECT_EQ(j["level"], "verbose");
  EXPECT_EQ(j["component"], "worker");
  EXPECT_EQ(j["msg"], "iteration evaluated");
  EXPECT_EQ(j["sweep"], "3f2a");
  EXPECT_EQ(j["iteration"], 1);
  EXPECT_EQ(j["completeness"], 0.5);
  EXPECT_EQ(j["verdict_yes"], false);
  EXPECT_EQ(j["note"], "quote \" and\nnewline");
  absl::Time parsed;
  std::string error;
  EXPECT_TRUE(absl::ParseTime("%Y-%m-%dT%H:%M:%E3SZ", j["ts"].get<std::string>(),
                              absl::UTCTimeZone(), &parsed, &error))
      << error;
}

TEST(LogTest, JsonStaysValidForBytesThatAreNotUtf8) {
  Capture capture(LogLevel::kInfo, LogFormat::kJson);
  LogWarning("gateway", "provider said \xff\xfe", {{"reply", "\xc3"}});
  ASSERT_EQ(capture.lines().size(), 1u);
  EXPECT_TRUE(nlohmann::json::accept(capture.lines()[0])) << capture.lines()[0];
}

TEST(LogTest, TextMessageStaysOneLine) {
  Capture capture(LogLevel::kInfo, LogFormat::kText);
  LogError("coordinator", "first\nsecond");
  ASSERT_EQ(capture.lines().size(), 1u);
  EXPECT_THAT(capture.lines()[0], HasSubstr("ERROR coordinator: first\\nsecond"));
}

TEST(LogTest, LevelFiltersLessSevereEvents) {
  Capture capture(LogLevel::kWarning, LogFormat::kText);
  EXPECT_FALSE(LogEnabled(LogLevel::kInfo));
  EXPECT_TRUE(LogEnabled(LogLevel::kWarning));
  LogVerbose("c", "verbose");
  LogInfo("c", "info");
  LogWarning("c", "warning");
  LogError("c", "error");
  const std::vector<std::string> lines = capture.lines();
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_THAT(lines[0], HasSubstr("WARNING c: warning"));
  EXPECT_THAT(lines[1], HasSubstr("ERROR c: error"));
}

TEST(LogTest, VerboseIsOffByDefault) {
  EXPECT_EQ(GetLogLevel(), LogLevel::kInfo);
  EXPECT_FALSE(LogEnabled(LogLevel::kVerbose));
  EXPECT_EQ(GetLogFormat(), LogFormat::kText);
}

TEST(LogTest, CredentialFieldsAreRedacted) {
  Capture capture(LogLevel::kInfo, LogFormat::kText);
  LogInfo("gateway", "call", {{"api_key", "sk-secret"}, {"auth_token", "abc"}, {"tokens", 42}});
  ASSERT_EQ(capture.lines().size(), 1u);
  EXPECT_THAT(capture.lines()[0], Not(HasSubstr("sk-secret")));
  EXPECT_THAT(capture.lines()[0], Not(HasSubstr("abc")));
  EXPECT_THAT(capture.lines()[0], HasSubstr("api_key=[redacted]"));
  EXPECT_THAT(capture.lines()[0], HasSubstr("tokens=42"));  // a count, not a credential
}

TEST(LogTest, ConcurrentLinesNeverInterleave) {
  Capture capture(LogLevel::kInfo, LogFormat::kJson);
  constexpr int kThreads = 8;
  constexpr int kLines = 200;
  const std::string payload(300, 'x');
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([t, &payload] {
      for (int i = 0; i < kLines; ++i) {
        LogInfo("test", payload, {{"thread", t}, {"line", i}});
      }
    });
  }
  for (std::thread& t : threads) t.join();
  const std::vector<std::string> lines = capture.lines();
  ASSERT_EQ(lines.size(), static_cast<size_t>(kThreads * kLines));
  std::vector<int> next(kThreads, 0);
  for (const std::string& line : lines) {
    const nlohmann::json j = nlohmann::json::parse(line);  // throws (fails) on a torn line
    ASSERT_EQ(j["msg"], payload);
    const int t = j["thread"];
    EXPECT_EQ(j["line"], next[t]++) << "each thread's lines arrive whole and in order";
  }
}

TEST(LogTest, LevelAndFormatFlagsParse) {
  LogLevel level;
  LogFormat format;
  std::string error;
  EXPECT_TRUE(AbslParseFlag("verbose", &level, &error));
  EXPECT_EQ(level, LogLevel::kVerbose);
  EXPECT_TRUE(AbslParseFlag("debug", &level, &error));
  EXPECT_EQ(level, LogLevel::kVerbose);
  EXPECT_TRUE(AbslParseFlag("warning", &level, &error));
  EXPECT_EQ(level, LogLevel::kWarning);
  EXPECT_FALSE(AbslParseFlag("loud", &level, &error));
  EXPECT_TRUE(AbslParseFlag("json", &format, &error));
  EXPECT_EQ(format, LogFormat::kJson);
  EXPECT_FALSE(AbslParseFlag("xml", &format, &error));
}

}  // namespace
}  // namespace uavfarm::base
