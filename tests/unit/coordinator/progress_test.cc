// The progress line of `uavfarm run` / `submit` / `watch`: it fits the terminal it is drawn in
// (a wrapped line scrolls on every redraw), giving up its least important parts first.
#include "coordinator/progress.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace uavfarm::coordinator {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

v1::SweepStatus Running() {
  v1::SweepStatus s;
  s.set_state(v1::SWEEP_RUNNING);
  s.set_total(948);
  s.set_done(400);
  s.set_failed(12);
  s.set_running(30);
  s.set_elapsed_s(125);
  s.set_eta_s(160);
  s.set_llm_calls(1234);
  s.set_tokens(2'345'678);
  s.set_cost_usd(12.5);
  (*s.mutable_worker_rates())["worker-a"] = 61;
  (*s.mutable_worker_rates())["worker-b"] = 59;
  return s;
}

TEST(ProgressTest, UnlimitedLinesSayEverything) {
  const std::string line = FormatProgress(Running());
  EXPECT_THAT(line, HasSubstr(" 43% 412/948"));
  EXPECT_THAT(line, HasSubstr("ETA 2m40s  | done"));
  EXPECT_THAT(line, HasSubstr("elapsed 2m05s"));
  EXPECT_THAT(line, HasSubstr("done 400, failed 12, running 30"));
  EXPECT_THAT(line, HasSubstr("LLM calls 1234, tokens 2.3M, $12.50"));
  EXPECT_THAT(line, HasSubstr("worker-a 61/min worker-b 59/min"));
}

TEST(ProgressTest, ALineFitsItsTerminalGivingUpTheLeastImportantPartsFirst) {
  for (int columns : {40, 79, 100, 159, 200}) {
    const std::string line = FormatProgress(Running(), columns);
    EXPECT_LE(static_cast<int>(line.size()), columns) << columns << ": " << line;
    EXPECT_THAT(line, HasSubstr("412/948")) << columns;  // Always: how far, and when done.
    EXPECT_THAT(line, HasSubstr("ETA 2m40s")) << columns;
  }
  const std::string narrow = FormatProgress(Running(), 79);
  EXPECT_THAT(narrow, HasSubstr("done 400, failed 12"));
  EXPECT_THAT(narrow, Not(HasSubstr("/min")));  // Worker rates go first...
  EXPECT_THAT(FormatProgress(Running(), 60), Not(HasSubstr("LLM calls")));  // ...then usage.
  EXPECT_THAT(FormatProgress(Running(), 200), HasSubstr("worker-b 59/min"));
}

}  // namespace
}  // namespace uavfarm::coordinator
