// The coordinator's durable state: sweeps, episodes, leases and results in one SQLite file.
//
// The journal is the coordinator's only state, so a coordinator killed at any instant and
// restarted resumes every sweep from it. The file is in WAL mode with a versioned schema; every
// state change is one transaction, and a result is written in the same transaction that closes
// its lease, so a result is never lost and never counted twice. Lease times are wall-clock
// (absl::Time, stored as seconds since the epoch) because they must survive a restart; they
// never feed a result.
//
// Thread-safe: one connection guarded by a mutex.
#ifndef UAVFARM_COORDINATOR_JOURNAL_H_
#define UAVFARM_COORDINATOR_JOURNAL_H_

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "uavfarm/v1/farm.pb.h"

struct sqlite3;

namespace uavfarm::coordinator {

namespace journal_internal {
class StatementCache;  // Prepared statements of one connection (journal.cc).
}  // namespace journal_internal

// Counts of a sweep's episodes by status.
struct SweepCounts {
  int total = 0;
  int pending = 0;
  int running = 0;
  int done = 0;
  int failed = 0;
  int cancelled = 0;
};

// A sweep as journalled.
struct SweepRow {
  std::string sweep_id;
  v1::SweepSpec spec;
  v1::SweepState state = v1::SWEEP_RUNNING;
  absl::Time submitted_at = absl::UnixEpoch();  // Wall clock, for elapsed time and ETA only.
  absl::Time finished_at = absl::UnixEpoch();   // UnixEpoch() while the sweep runs.
};

// An episode handed out under a lease.
struct LeaseRow {
  std::string lease_id;
  std::string worker_id;
  v1::EpisodeSpec episode;
  absl::Time expires_at = absl::UnixEpoch();
};

// Where one episode stands in the journal.
struct EpisodeState {
  std::string episode_id;
  v1::EpisodeStatus status = v1::EPISODE_PENDING;
  int attempts = 0;      // Attempts started so far.
  std::string failure;   // The last failed attempt's reason ("" = none).
  std::string worker_id; // Who holds or last held its lease ("" = never leased).
};

// What listing an episode needs of its result, read without parsing its iterations (a result
// with its traces is tens of kilobytes; a list of 10 000 must not parse them all).
struct ResultSummary {
  std::string episode_id;
  v1::EpisodeStatus status = v1::EPISODE_STATUS_UNSPECIFIED;
  std::vector<int> iterations;  // The iteration number of each record, in order.
  std::vector<v1::CapResult> caps;
  std::string failure_reason;
};

// What happened to a reported result.
enum class CommitOutcome {
  kAccepted,      // New result, recorded.
  kDuplicate,     // The episode already has a result: acknowledged and ignored.
  kRetry,         // A failed attempt; the episode goes back to pending.
  kFailed,        // A failed attempt that was the last allowed; recorded as failed.
  kUnknownLease,  // No such episode in the journal.
};

class Journal {
 public:
  static constexpr int kSchemaVersion = 1;

  // Opens (creating or upgrading) the journal at `path`.
  static absl::StatusOr<std::unique_ptr<Journal>> Open(const std::string& path);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  // Records a new sweep and all its episodes in one transaction. AlreadyExists if the sweep id
  // is journalled already (nothing is changed then). InvalidArgument, naming the task and the
  // field, when a string of the spec or of an episode is not valid UTF-8: it could be stored
  // but not read back, and every lease would then fail on it.
  absl::Status CreateSweep(const std::string& sweep_id, const v1::SweepSpec& spec,
                           const std::vector<v1::EpisodeSpec>& episodes, absl::Time now);

  // The sweep, or NotFound naming the id.
  absl::StatusOr<SweepRow> GetSweep(const std::string& sweep_id);
  // Every sweep, oldest first.
  absl::StatusOr<std::vector<SweepRow>> ListSweeps();
  absl::StatusOr<SweepCounts> Counts(const std::string& sweep_id);

  // The sweep's episodes that failed on every attempt, grouped by failure reason with the
  // episode's own coordinates taken out ("generator call of iteration 2 (task 7): X" counts as
  // "generator call: X"), most frequent first.
  absl::StatusOr<std::vector<std::pair<std::string, int>>> FailureCounts(
      const std::string& sweep_id);

  // Hands out up to `max` episodes to `worker_id`: pending ones and ones whose lease expired
  // before `now` (an expired lease counts as a failed attempt; past max_attempts the episode is
  // recorded failed instead). Longest episodes first within a sweep; round-robin across running
  // sweeps so concurrent sweeps share the workers fairly. An episode whose stored spec does
  // not parse is recorded failed with a reason naming it, never handed out, and never fails
  // the lease of any other episode.
  absl::StatusOr<std::vector<LeaseRow>> Lease(const std::string& worker_id, int max,
                                              absl::Time now, absl::Duration ttl);

  // Extends the given leases to `now + ttl`; returns the ids that are no longer held.
  absl::StatusOr<std::vector<std::string>> Heartbeat(const std::string& worker_id,
                                                     const std::vector<std::string>& lease_ids,
                                                     absl::Time now, absl::Duration ttl);

  // Commits a worker's report. A DONE result is stored with the episode closed; a FAILED one
  // is an attempt that failed. Idempotent by episode id. A result holding invalid UTF-8 (which
  // would store but not read back) is stored with each bad sequence replaced by U+FFFD.
  absl::StatusOr<CommitOutcome> Commit(const std::string& lease_id,
                                       const v1::EpisodeResult& result, absl::Time now);

  // Marks every pending episode of the sweep cancelled and the sweep cancelled; returns how many.
  absl::StatusOr<int> Cancel(const std::string& sweep_id, absl::Time now);

  // Undoes Cancel: the sweep's cancelled episodes are pending again and the sweep running;
  // returns how many. A running sweep is left as it is (0); FailedPrecondition for a sweep that
  // is done, NotFound for an unknown id.
  absl::StatusOr<int> Resume(const std::string& sweep_id);

  // Hands back every lease `worker_id` holds: its episodes are pending again at once and the
  // attempt is not counted, since nothing failed (the worker stopped, or died and is the
  // journal's only user, as an embedded run is). Returns how many.
  absl::StatusOr<int> ReleaseLeases(const std::string& worker_id);

  // Marks the sweep done when no episode is pending or running; returns whether it is done.
  absl::StatusOr<bool> FinishIfComplete(const std::string& sweep_id, absl::Time now);

  // The sweep's episode specs, in plan order. A row whose spec does not parse (damaged on
  // disk) reads as a spec holding only its episode and sweep ids.
  absl::StatusOr<std::vector<v1::EpisodeSpec>> Episodes(const std::string& sweep_id);

  // Where each of the sweep's episodes stands, in plan order (the order of Episodes()).
  absl::StatusOr<std::vector<EpisodeState>> EpisodeStates(const std::string& sweep_id);

  // The sweep's results as summaries, in plan order.
  absl::StatusOr<std::vector<ResultSummary>> ResultSummaries(const std::string& sweep_id);

  // One episode's result; nullopt while it has none.
  absl::StatusOr<std::optional<v1::EpisodeResult>> Result(const std::string& episode_id);

  // The sweep's results (done and failed episodes), in plan order. A stored result that does
  // not parse stands as that episode's failure, its reason naming the episode (logged as an
  // error once per episode), so one bad row does not hide the others or stop the report.
  // ResultSummaries does the same.
  absl::StatusOr<std::vector<v1::EpisodeResult>> Results(const std::string& sweep_id);

  // The first storage error the journal met (disk full, I/O error, read-only file or
  // directory), e.g. "disk full writing /runs/x/journal.db: database or disk is full"; OK if
  // none. The failed transaction was rolled back, so nothing committed is lost, but no later
  // write can be trusted to land: an owner such as the embedded run stops on it.
  absl::Status StorageError();

  // Stored reports by format ("md", "csv", ...).
  absl::Status PutReport(const std::string& sweep_id, const std::string& format,
                         const std::string& content);
  absl::StatusOr<std::string> GetReport(const std::string& sweep_id, const std::string& format);

 private:
  explicit Journal(sqlite3* db);
  absl::Status Exec(const char* sql) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::StatusOr<SweepCounts> CountsLocked(const std::string& sweep_id)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  // The stand-in for an unreadable result row of `episode_id`, logged as an error the first
  // time this journal meets it.
  v1::EpisodeResult UnreadableResult(const std::string& episode_id, const std::string& sweep_id)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  // Keeps the first storage error of an SQLite result code (see StorageError).
  void NoteError(int extended_code);

  absl::Mutex storage_mu_;
  absl::Status storage_error_ ABSL_GUARDED_BY(storage_mu_);
  std::string path_;  // For messages only.
  absl::Mutex mu_;
  sqlite3* db_ ABSL_GUARDED_BY(mu_);
  std::set<std::string> reported_unreadable_ ABSL_GUARDED_BY(mu_);
  std::unique_ptr<journal_internal::StatementCache> statements_ ABSL_GUARDED_BY(mu_);
};

}  // namespace uavfarm::coordinator

#endif  // UAVFARM_COORDINATOR_JOURNAL_H_
