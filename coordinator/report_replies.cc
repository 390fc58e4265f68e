#include "coordinator/report_replies.h"

#include "absl/strings/str_cat.h"
#include "coordinator/report.h"

namespace uavfarm::coordinator {
namespace report_internal {

using scoring::Cell;

bool Evaluated(const v1::IterationRecord& it) {
  return !it.evaluator_reply().empty() || !it.evaluator_finish_reason().empty();
}

TruncationCounter::Key TruncationCounter::KeyOf(const v1::EpisodeSpec& e) {
  return std::make_tuple(e.suite(), e.method().name(), e.evaluator_config().name());
}

TruncationCounter::TruncationCounter(const std::vector<v1::EpisodeSpec>& episodes) {
  for (const v1::EpisodeSpec& e : episodes) {
    if (index_.emplace(KeyOf(e), cells_.size()).second) {
      cells_.push_back({e.suite(), e.method().name(), e.evaluator_config().name()});
    }
  }
}

int64_t TruncationCounter::Add(const v1::EpisodeSpec& episode, const v1::EpisodeResult& result) {
  Count& cut = cells_[index_.at(KeyOf(episode))];
  ++cut.episodes;
  int64_t episode_cut = 0;
  for (const v1::IterationRecord& rec : result.iterations()) {
    ++cut.generator;
    cut.evaluator += Evaluated(rec) ? 1 : 0;
    cut.generator_truncated += rec.generator_truncated() ? 1 : 0;
    cut.evaluator_truncated += rec.evaluator_truncated() ? 1 : 0;
    episode_cut += (rec.generator_truncated() ? 1 : 0) + (rec.evaluator_truncated() ? 1 : 0);
  }
  cut.episodes_truncated += episode_cut > 0 ? 1 : 0;
  return episode_cut;
}

std::optional<scoring::Table> TruncationCounter::Table() const {
  int64_t generator = 0, evaluator = 0, truncated = 0;
  int episodes = 0, affected = 0;
  for (const Count& c : cells_) {
    generator += c.generator;
    evaluator += c.evaluator;
    truncated += c.generator_truncated + c.evaluator_truncated;
    episodes += c.episodes;
    affected += c.episodes_truncated;
  }
  if (truncated == 0) return std::nullopt;
  scoring::Table t;
  t.title = "Replies cut off at the token limit (finish reason \"length\")";
  t.label = "truncated-replies";
  t.groups = {{"", 3}, {"Generator", 2}, {"Evaluator", 2}, {"", 2}};
  for (const char* h : {"Suite", "Method", "Configuration"}) {
    t.columns.push_back({h, scoring::Align::kLeft});
  }
  for (const char* h : {"Replies", "Truncated", "Replies", "Truncated", "Episodes",
                        "Episodes with a truncated reply"}) {
    t.columns.push_back({h});
  }
  for (const Count& c : cells_) {
    if (c.episodes == 0) continue;
    t.AddRow({Cell::Text(c.suite), Cell::Text(c.method), Cell::Text(c.config),
              Cell::Number(static_cast<double>(c.generator), 0),
              Cell::Number(static_cast<double>(c.generator_truncated), 0),
              Cell::Number(static_cast<double>(c.evaluator), 0),
              Cell::Number(static_cast<double>(c.evaluator_truncated), 0),
              Cell::Number(c.episodes, 0), Cell::Number(c.episodes_truncated, 0)});
  }
  t.notes.push_back(
      "A reply is truncated when the provider's finish reason is \"length\": it stopped at "
      "max_tokens, or a reasoning model spent the budget thinking. It is scored like any other "
      "reply (the code or the verdict is read from what arrived); the iteration records mark it "
      "(generator_truncated, evaluator_truncated). Self-evaluating methods count their "
      "self-evaluations as evaluator replies.");
  t.notes.push_back(absl::StrCat(
      "n = ", generator + evaluator, " replies (", generator, " generator, ", evaluator,
      " evaluator) in ", episodes, " episodes, every iteration of every episode including failed "
      "ones; ", truncated, " truncated, in ", affected, " episodes."));
  t.notes.push_back("Interval method: none (counts).");
  return t;
}

}  // namespace report_internal

void LlmUsage::Add(const v1::EpisodeResult& result) {
  for (const v1::IterationRecord& it : result.iterations()) {
    calls += 1 + (report_internal::Evaluated(it) ? 1 : 0);
    tokens += it.generator_usage().prompt_tokens() + it.generator_usage().completion_tokens() +
              it.evaluator_usage().prompt_tokens() + it.evaluator_usage().completion_tokens();
    cost_usd += it.cost_usd();
  }
}

}  // namespace uavfarm::coordinator
