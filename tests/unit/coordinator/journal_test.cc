#include "coordinator/journal.h"

#include <filesystem>
#include <set>

#include <sqlite3.h>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/unix_time.h"

namespace uavfarm::coordinator {
namespace {

std::string FreshPath() {
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) /
       absl::StrCat(::testing::UnitTest::GetInstance()->current_test_info()->name(), ".db"))
          .string();
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  return path;
}

std::vector<v1::EpisodeSpec> Episodes(const std::string& sweep, int n) {
  std::vector<v1::EpisodeSpec> out;
  for (int i = 0; i < n; ++i) {
    v1::EpisodeSpec e;
    e.set_episode_id(absl::StrCat(sweep, "-e", i));
    e.set_sweep_id(sweep);
    out.push_back(e);
  }
  return out;
}

v1::EpisodeResult Done(const LeaseRow& lease, const std::string& marker = "") {
  v1::EpisodeResult r;
  r.set_episode_id(lease.episode.episode_id());
  r.set_sweep_id(lease.episode.sweep_id());
  r.set_status(v1::EPISODE_DONE);
  r.set_worker_id(lease.worker_id + marker);
  return r;
}

TEST(JournalTest, LeaseCommitAndFinish) {
  auto j = Journal::Open(FreshPath());
  ASSERT_TRUE(j.ok()) << j.status();
  ASSERT_TRUE((*j)->CreateSweep("s", v1::SweepSpec(), Episodes("s", 3), At(0)).ok());
  EXPECT_EQ((*j)->CreateSweep("s", v1::SweepSpec(), Episodes("s", 3), At(0)).code(),
            absl::StatusCode::kAlreadyExists);
  auto leases = (*j)->Lease("w1", 2, At(10), absl::Seconds(30));
  ASSERT_TRUE(leases.ok());
  ASSERT_EQ(leases->size(), 2u);
  EXPECT_EQ((*leases)[0].episode.episode_id(), "s-e0");
  EXPECT_EQ((*leases)[0].episode.attempt(), 1);
  EXPECT_EQ((*j)->Counts("s")->running, 2);
  EXPECT_EQ(*(*j)->Commit((*leases)[0].lease_id, Done((*leases)[0]), At(11)),
            CommitOutcome::kAccepted);
  // A late duplicate is acknowledged and ignored.
  EXPECT_EQ(*(*j)->Commit((*leases)[0].lease_id, Done((*leases)[0], "-dup"), At(12)),
            CommitOutcome::kDuplicate);
  EXPECT_FALSE(*(*j)->FinishIfComplete("s", At(12)));
  EXPECT_EQ(*(*j)->Commit((*leases)[1].lease_id, Done((*leases)[1]), At(12)),
            CommitOutcome::kAccepted);
  auto last = (*j)->Lease("w1", 5, At(13), absl::Seconds(30));
  ASSERT_EQ(last->size(), 1u);
  EXPECT_EQ(*(*j)->Commit((*last)[0].lease_id, Done((*last)[0]), At(14)), CommitOutcome::kAccepted);
  EXPECT_TRUE(*(*j)->FinishIfComplete("s", At(15)));
  EXPECT_EQ((*j)->GetSweep("s")->state, v1::SWEEP_DONE);
  auto results = (*j)->Results("s");
  ASSERT_EQ(results->size(), 3u);
  EXPECT_EQ((*results)[0].worker_id(), "w1");  // The first result stands.
  EXPECT_EQ((*results)[2].episode_id(), "s-e2");
}

TEST(JournalTest, ExpiredLeaseIsHandedOutAgainAndCountedAsAnAttempt) {
  auto j = Journal::Open(FreshPath());
  ASSERT_TRUE(j.ok());
  v1::SweepSpec spec;
  spec.set_max_attempts(2);
  ASSERT_TRUE((*j)->CreateSweep("s", spec, Episodes("s", 1), At(0)).ok());
  auto first = (*j)->Lease("dead-worker", 1, At(0), absl::Seconds(5));
  ASSERT_EQ(first->size(), 1u);
  EXPECT_TRUE((*j)->Lease("w2", 1, At(4), absl::Seconds(5))->empty());  // Not expired yet.
  auto second = (*j)->Lease("w2", 1, At(6), absl::Seconds(5));
  ASSERT_EQ(second->size(), 1u);
  EXPECT_EQ((*second)[0].episode.attempt(), 2);
  EXPECT_NE((*second)[0].lease_id, (*first)[0].lease_id);
  // The dead worker's heartbeat learns it lost the lease.
  auto lost = (*j)->Heartbeat("dead-worker", {(*first)[0].lease_id}, At(7), absl::Seconds(5));
  EXPECT_THAT(*lost, ::testing::ElementsAre((*first)[0].lease_id));
  // Second attempt expires too: past max_attempts the episode is recorded failed.
  EXPECT_TRUE((*j)->Lease("w3", 1, At(20), absl::Seconds(5))->empty());
  EXPECT_EQ((*j)->Counts("s")->failed, 1);
  auto results = (*j)->Results("s");
  ASSERT_EQ(results->size(), 1u);
  EXPECT_EQ((*results)[0].status(), v1::EPISODE_FAILED);
  EXPECT_THAT((*results)[0].failure_reason(), ::testing::HasSubstr("lease expired"));
}

TEST(JournalTest, HeartbeatKeepsALeaseAlive) {
  auto j = Journal::Open(FreshPath());
  ASSERT_TRUE((*j)->CreateSweep("s", v1::SweepSpec(), Episodes("s", 1), At(0)).ok());
  auto l = (*j)->Lease("w", 1, At(0), absl::Seconds(5));
  for (double t = 4; t < 30; t += 4) {
    EXPECT_TRUE((*j)->Heartbeat("w", {(*l)[0].lease_id}, At(t), absl::Seconds(5))->empty());
    EXPECT_TRUE((*j)->Lease("thief", 1, At(t + 1), absl::Seconds(5))->empty());
  }
}

TEST(JournalTest, FailedAttemptsRetryThenFailWithReason) {
  auto j = Journal::Open(FreshPath());
  v1::SweepSpec spec;
  spec.set_max_attempts(2);
  ASSERT_TRUE((*j)->CreateSweep("s", spec, Episodes("s", 1), At(0)).ok());
  for (int attempt = 1; attempt <= 2; ++attempt) {
    auto l = (*j)->Lease("w", 1, At(attempt), absl::Seconds(30));
    ASSERT_EQ(l->size(), 1u);
    v1::EpisodeResult r = Done((*l)[0]);
    r.set_status(v1::EPISODE_FAILED);
    r.set_failure_reason("gateway unavailable");
    EXPECT_EQ(*(*j)->Commit((*l)[0].lease_id, r, At(attempt)),
              attempt == 1 ? CommitOutcome::kRetry : CommitOutcome::kFailed);
  }
  EXPECT_EQ((*j)->Counts("s")->failed, 1);
  EXPECT_EQ((*j)->Results("s")->at(0).failure_reason(), "gateway unavailable");
  EXPECT_TRUE(*(*j)->FinishIfComplete("s", At(5)));
}

TEST(JournalTest, LongestEpisodesAreHandedOutFirst) {
  auto j = Journal::Open(FreshPath());
  std::vector<v1::EpisodeSpec> eps = Episodes("s", 3);
  eps[0].set_iteration_cap(0);
  eps[1].set_iteration_cap(10);
  eps[2].set_iteration_cap(6);
  ASSERT_TRUE((*j)->CreateSweep("s", v1::SweepSpec(), eps, At(0)).ok());
  auto l = (*j)->Lease("w", 3, At(1), absl::Seconds(30));
  ASSERT_EQ(l->size(), 3u);
  EXPECT_EQ((*l)[0].episode.episode_id(), "s-e1");
  EXPECT_EQ((*l)[1].episode.episode_id(), "s-e2");
  EXPECT_EQ((*l)[2].episode.episode_id(), "s-e0");
  for (const auto& row : *l) ASSERT_TRUE((*j)->Commit(row.lease_id, Done(row), At(2)).ok());
  auto results = (*j)->Results("s");  // Results keep plan order.
  EXPECT_EQ((*results)[0].episode_id(), "s-e0");
}

TEST(JournalTest, ConcurrentSweepsShareWorkersRoundRobin) {
  auto j = Journal::Open(FreshPath());
  ASSERT_TRUE((*j)->CreateSweep("a", v1::SweepSpec(), Episodes("a", 10), At(0)).ok());
  ASSERT_TRUE((*j)->CreateSweep("b", v1::SweepSpec(), Episodes("b", 10), At(1)).ok());
  auto l = (*j)->Lease("w", 4, At(2), absl::Seconds(30));
  ASSERT_EQ(l->size(), 4u);
  std::multiset<std::string> sweeps;
  for (const auto& row : *l) sweeps.insert(row.episode.sweep_id());
  EXPECT_EQ(sweeps.count("a"), 2u);
  EXPECT_EQ(sweeps.count("b"), 2u);
}

TEST(JournalTest, CancelStopsHandingOutWork) {
  auto j = Journal::Open(FreshPath());
  ASSERT_TRUE((*j)->CreateSweep("s", v1::SweepSpec(), Episodes("s", 5), At(0)).ok());
  auto l = (*j)->Lease("w", 1, At(1), absl::Seconds(30));
  EXPECT_EQ(*(*j)->Cancel("s", At(2)), 4);
  EXPECT_TRUE((*j)->Lease("w", 5, At(3), absl::Seconds(30))->empty());
  EXPECT_EQ((*j)->GetSweep("s")->state, v1::SWEEP_CANCELLED);
  EXPECT_EQ((*j)->Cancel("nope", At(3)).status().code(), absl::StatusCode::kNotFound);
  // The running episode may still report.
  EXPECT_EQ(*(*j)->Commit((*l)[0].lease_id, Done((*l)[0]), At(4)), CommitOutcome::kAccepted);
}

TEST(JournalTest, ReopenedJournalResumesWhereItWas) {
  const std::string path = FreshPath();
  std::string lease_id;
  {
    auto j = Journal::Open(path);
    ASSERT_TRUE((*j)->CreateSweep("s", v1::SweepSpec(), Episodes("s", 3), At(0)).ok());
    auto l = (*j)->Lease("w", 2, At(1), absl::Seconds(10));
    ASSERT_EQ(*(*j)->Commit((*l)[0].lease_id, Done((*l)[0]), At(2)), CommitOutcome::kAccepted);
    lease_id = (*l)[1].lease_id;
    ASSERT_TRUE((*j)->PutReport("s", "md", "# r").ok());
  }
  auto j = Journal::Open(path);
  ASSERT_TRUE(j.ok()) << j.status();
  SweepCounts c = *(*j)->Counts("s");
  EXPECT_EQ(c.done, 1);
  EXPECT_EQ(c.running, 1);
  EXPECT_EQ(c.pending, 1);
  EXPECT_EQ(*(*j)->GetReport("s", "md"), "# r");
  EXPECT_EQ((*j)->GetReport("s", "csv").status().code(), absl::StatusCode::kNotFound);
  // The lease held before the restart still commits.
  v1::EpisodeResult r;
  r.set_episode_id("s-e1");
  r.set_status(v1::EPISODE_DONE);
  EXPECT_EQ(*(*j)->Commit(lease_id, r, At(3)), CommitOutcome::kAccepted);
  EXPECT_EQ((*j)->GetSweep("zzz").status().code(), absl::StatusCode::kNotFound);
}

// What a script printing chr(0xD800) used to put into a result: an encoded surrogate.
constexpr char kEncodedSurrogate[] = "\xED\xA0\x80";
constexpr char kReplacement[] = "\xEF\xBF\xBD";

// Runs every pending episode of `sweep` to a DONE result; returns how many it completed.
int CompleteAll(Journal& j, const std::string& sweep, double now) {
  int done = 0;
  while (true) {
    auto leases = j.Lease("w", 8, At(now), absl::Seconds(30));
    if (!leases.ok() || leases->empty()) return done;
    for (const LeaseRow& l : *leases) {
      if (l.episode.sweep_id() != sweep) continue;
      if (*j.Commit(l.lease_id, Done(l), At(now)) == CommitOutcome::kAccepted) ++done;
    }
  }
}

TEST(JournalTest, AResultHoldingInvalidUtf8IsStoredReadableWithReplacementCharacters) {
  auto j = Journal::Open(FreshPath());
  ASSERT_TRUE((*j)->CreateSweep("s", v1::SweepSpec(), Episodes("s", 2), At(0)).ok());
  auto leases = (*j)->Lease("w", 2, At(1), absl::Seconds(30));
  ASSERT_EQ(leases->size(), 2u);
  v1::EpisodeResult hostile = Done((*leases)[0]);
  hostile.add_iterations()->mutable_trace()->set_log(absl::StrCat("a", kEncodedSurrogate, "b\n"));
  EXPECT_EQ(*(*j)->Commit((*leases)[0].lease_id, hostile, At(2)), CommitOutcome::kAccepted);
  EXPECT_EQ(*(*j)->Commit((*leases)[1].lease_id, Done((*leases)[1]), At(2)),
            CommitOutcome::kAccepted);

  auto results = (*j)->Results("s");
  ASSERT_TRUE(results.ok()) << results.status();
  ASSERT_EQ(results->size(), 2u);
  EXPECT_EQ((*results)[0].status(), v1::EPISODE_DONE);
  EXPECT_EQ((*results)[0].iterations(0).trace().log(),
            absl::StrCat("a", kReplacement, kReplacement, kReplacement, "b\n"));
  auto one = (*j)->Result((*results)[0].episode_id());
  ASSERT_TRUE(one.ok()) << one.status();
  ASSERT_TRUE(one->has_value());
  auto summaries = (*j)->ResultSummaries("s");
  ASSERT_TRUE(summaries.ok()) << summaries.status();
  EXPECT_EQ(summaries->size(), 2u);

  // A sweep submitted afterwards runs to the end.
  ASSERT_TRUE((*j)->CreateSweep("t", v1::SweepSpec(), Episodes("t", 3), At(3)).ok());
  EXPECT_EQ(CompleteAll(**j, "t", 4), 3);
  EXPECT_TRUE(*(*j)->FinishIfComplete("t", At(5)));
}

TEST(JournalTest, ASpecWithInvalidUtf8TaskTextIsRefusedNamingTheTask) {
  auto j = Journal::Open(FreshPath());
  std::vector<v1::EpisodeSpec> episodes = Episodes("s", 2);
  episodes[1].mutable_task()->set_id("basic/2");
  episodes[1].mutable_task()->set_text("Fly 5 meters d\xFFown.");
  const absl::Status refused = (*j)->CreateSweep("s", v1::SweepSpec(), episodes, At(0));
  EXPECT_EQ(refused.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.message(), ::testing::HasSubstr("task basic/2"));
  EXPECT_THAT(refused.message(), ::testing::HasSubstr("task.text"));
  EXPECT_EQ((*j)->GetSweep("s").status().code(), absl::StatusCode::kNotFound);

  // Nothing was stored, so every other sweep leases and finishes.
  ASSERT_TRUE((*j)->CreateSweep("t", v1::SweepSpec(), Episodes("t", 3), At(1)).ok());
  EXPECT_EQ(CompleteAll(**j, "t", 2), 3);
}

TEST(JournalTest, UnreadableRowsFailTheirOwnEpisodeOnly) {
  const std::string path = FreshPath();
  auto j = Journal::Open(path);
  ASSERT_TRUE((*j)->CreateSweep("s", v1::SweepSpec(), Episodes("s", 3), At(0)).ok());
  ASSERT_TRUE((*j)->CreateSweep("t", v1::SweepSpec(), Episodes("t", 2), At(0)).ok());
  auto first = (*j)->Lease("w", 1, At(1), absl::Seconds(30));  // s-e0
  ASSERT_EQ(first->size(), 1u);
  ASSERT_EQ(*(*j)->Commit((*first)[0].lease_id, Done((*first)[0]), At(1)),
            CommitOutcome::kAccepted);
  // Rows written by an older build, or damaged on disk: a spec and a result that do not parse
  // (a string field holding 0xFF; a message cut short).
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  const std::string bad_spec = "\x0A\x01\xFF";  // EpisodeSpec.episode_id = "\xFF"
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "UPDATE episodes SET spec=? WHERE episode_id='s-e1'", -1, &st, nullptr);
  sqlite3_bind_blob(st, 1, bad_spec.data(), static_cast<int>(bad_spec.size()), SQLITE_TRANSIENT);
  ASSERT_EQ(sqlite3_step(st), SQLITE_DONE);
  sqlite3_finalize(st);
  const std::string bad_result = "\x0A\x05" "ab";  // Cut short.
  sqlite3_prepare_v2(db, "UPDATE results SET result=? WHERE episode_id='s-e0'", -1, &st, nullptr);
  sqlite3_bind_blob(st, 1, bad_result.data(), static_cast<int>(bad_result.size()),
                    SQLITE_TRANSIENT);
  ASSERT_EQ(sqlite3_step(st), SQLITE_DONE);
  sqlite3_finalize(st);
  sqlite3_prepare_v2(db, "DELETE FROM result_summaries WHERE episode_id='s-e0'", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_DONE);
  sqlite3_finalize(st);
  sqlite3_close(db);

  // Leasing goes on past the unreadable spec: s-e2 and both of t's episodes are handed out.
  std::set<std::string> leased;
  while (true) {
    auto l = (*j)->Lease("w", 8, At(2), absl::Seconds(30));
    ASSERT_TRUE(l.ok()) << l.status();
    if (l->empty()) break;
    for (const LeaseRow& row : *l) {
      leased.insert(row.episode.episode_id());
      ASSERT_EQ(*(*j)->Commit(row.lease_id, Done(row), At(2)), CommitOutcome::kAccepted);
    }
  }
  EXPECT_EQ(leased, (std::set<std::string>{"s-e2", "t-e0", "t-e1"}));
  EXPECT_EQ((*j)->Counts("s")->failed, 1);
  EXPECT_TRUE(*(*j)->FinishIfComplete("s", At(3)));
  EXPECT_TRUE(*(*j)->FinishIfComplete("t", At(3)));

  // The unreadable result reads as that episode's failure, naming it; the others read.
  auto results = (*j)->Results("s");
  ASSERT_TRUE(results.ok()) << results.status();
  ASSERT_EQ(results->size(), 3u);
  EXPECT_EQ((*results)[0].episode_id(), "s-e0");
  EXPECT_EQ((*results)[0].status(), v1::EPISODE_FAILED);
  EXPECT_THAT((*results)[0].failure_reason(), ::testing::HasSubstr("result of episode s-e0"));
  EXPECT_EQ((*results)[1].status(), v1::EPISODE_FAILED);
  EXPECT_THAT((*results)[1].failure_reason(), ::testing::HasSubstr("spec of episode s-e1"));
  EXPECT_EQ((*results)[2].status(), v1::EPISODE_DONE);
  auto summaries = (*j)->ResultSummaries("s");
  ASSERT_TRUE(summaries.ok()) << summaries.status();
  ASSERT_EQ(summaries->size(), 3u);
  EXPECT_EQ((*summaries)[0].status, v1::EPISODE_FAILED);
  EXPECT_THAT((*summaries)[0].failure_reason, ::testing::HasSubstr("s-e0"));
  // The sweep's episodes still list, the damaged one under its id.
  auto episodes = (*j)->Episodes("s");
  ASSERT_TRUE(episodes.ok()) << episodes.status();
  ASSERT_EQ(episodes->size(), 3u);
  EXPECT_EQ((*episodes)[1].episode_id(), "s-e1");
  EXPECT_EQ((*episodes)[1].sweep_id(), "s");
  EXPECT_EQ((*episodes)[2].episode_id(), "s-e2");
}

}  // namespace
}  // namespace uavfarm::coordinator
