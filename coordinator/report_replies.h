// What the report counts of a sweep's LLM replies: whether an iteration asked the evaluator
// (LlmUsage::Add in report.h counts its calls, tokens and cost), and the replies cut off at the
// token limit (finish reason "length") per cell (suite, method, evaluator configuration), which
// become the truncated-replies table.
//
// Internal to the report (report.h is the contract); LlmUsage::Add lives in report_replies.cc.
#ifndef UAVFARM_COORDINATOR_REPORT_REPLIES_H_
#define UAVFARM_COORDINATOR_REPORT_REPLIES_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "scoring/table.h"
#include "uavfarm/v1/farm.pb.h"

namespace uavfarm::coordinator::report_internal {

// Whether the iteration asked the evaluator: a reasoning model that spent its budget thinking
// answers with no text, but with a finish reason.
bool Evaluated(const v1::IterationRecord& it);

// Counts replies and truncated replies per cell over every iteration of every episode, failed
// ones included. Its cells are in plan order, so the table does not depend on the order results
// landed.
class TruncationCounter {
 public:
  explicit TruncationCounter(const std::vector<v1::EpisodeSpec>& episodes);

  // Counts `result`, an episode of `episode`'s cell (one of the planned episodes); returns its
  // truncated replies.
  int64_t Add(const v1::EpisodeSpec& episode, const v1::EpisodeResult& result);

  // The "truncated-replies" table, one row per cell that has episodes; nullopt when no reply
  // was cut off, so a sweep without truncation (every synthetic sweep without max_tokens) is
  // unchanged.
  std::optional<scoring::Table> Table() const;

 private:
  struct Count {
    std::string suite, method, config;
    int64_t generator = 0, generator_truncated = 0;
    int64_t evaluator = 0, evaluator_truncated = 0;
    int episodes = 0, episodes_truncated = 0;
  };
  using Key = std::tuple<std::string, std::string, std::string>;
  static Key KeyOf(const v1::EpisodeSpec& e);

  std::vector<Count> cells_;
  std::map<Key, size_t> index_;
};

}  // namespace uavfarm::coordinator::report_internal

#endif  // UAVFARM_COORDINATOR_REPORT_REPLIES_H_
