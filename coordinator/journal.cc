#include "coordinator/journal.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/wire_format_lite.h>

#include <sqlite3.h>

#include <algorithm>
#include <functional>
#include <map>
#include <regex>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "base/log.h"
#include "base/proto_utf8.h"
#include "base/utf8.h"

namespace uavfarm::coordinator {
namespace {

// Times are REAL columns of seconds since the epoch (schema version 1), so they convert here
// and nowhere else.
double ColumnSeconds(absl::Time t) { return absl::ToDoubleSeconds(t - absl::UnixEpoch()); }
absl::Time TimeOfColumn(double seconds) { return absl::UnixEpoch() + absl::Seconds(seconds); }

// Episode status codes in the journal are the v1::EpisodeStatus numbers.
constexpr int kPending = v1::EPISODE_PENDING;
constexpr int kRunning = v1::EPISODE_RUNNING;
constexpr int kDone = v1::EPISODE_DONE;
constexpr int kFailed = v1::EPISODE_FAILED;


constexpr int kCancelled = v1::EPISODE_CANCELLED;

constexpr char kSchema[] = R"sql(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS sweeps(
  sweep_id TEXT PRIMARY KEY,
  seq INTEGER NOT NULL,
  spec BLOB NOT NULL,
  state INTEGER NOT NULL,
  submitted_at REAL NOT NULL,
  finished_at REAL NOT NULL DEFAULT 0);
CREATE TABLE IF NOT EXISTS episodes(
  episode_id TEXT PRIMARY KEY,
  sweep_id TEXT NOT NULL,
  seq INTEGER NOT NULL,
  spec BLOB NOT NULL,
  status INTEGER NOT NULL,
  priority INTEGER NOT NULL DEFAULT 0,
  attempts INTEGER NOT NULL DEFAULT 0,
  lease_id TEXT,
  worker_id TEXT,
  lease_expires REAL NOT NULL DEFAULT 0,
  failure TEXT NOT NULL DEFAULT '');
-- Lease order (priority DESC, seq) is the index order, so a lease reads one entry.
DROP INDEX IF EXISTS episodes_by_status;
CREATE INDEX IF NOT EXISTS episodes_by_lease_order
  ON episodes(status, sweep_id, priority DESC, seq);
CREATE INDEX IF NOT EXISTS episodes_by_lease ON episodes(lease_id);
CREATE TABLE IF NOT EXISTS results(
  episode_id TEXT PRIMARY KEY,
  sweep_id TEXT NOT NULL,
  seq INTEGER NOT NULL,
  result BLOB NOT NULL);
-- What listing episodes reads of a result (Journal::ResultSummaries), in a table of its own:
-- a column after `result` would make SQLite walk the result's overflow pages to reach it.
CREATE TABLE IF NOT EXISTS result_summaries(
  episode_id TEXT PRIMARY KEY,
  sweep_id TEXT NOT NULL,
  seq INTEGER NOT NULL,
  summary BLOB NOT NULL);
CREATE INDEX IF NOT EXISTS result_summaries_by_sweep ON result_summaries(sweep_id, seq);
CREATE INDEX IF NOT EXISTS results_by_sweep ON results(sweep_id, seq);
CREATE TABLE IF NOT EXISTS reports(
  sweep_id TEXT NOT NULL,
  format TEXT NOT NULL,
  content BLOB NOT NULL,
  PRIMARY KEY(sweep_id, format));
)sql";

}  // namespace

namespace journal_internal {

// The journal runs the same few statements for every lease and report; preparing each one
// anew cost more than running it, so they are prepared once per connection. A statement
// already in use (the same SQL nested in itself) is prepared afresh and finalized after use.
class StatementCache {
 public:
  StatementCache(sqlite3* db, std::function<void(int)> on_error)
      : db_(db), on_error_(std::move(on_error)) {}
  ~StatementCache() {
    for (auto& [sql, entry] : cached_) sqlite3_finalize(entry.stmt);
  }
  sqlite3* db() const { return db_; }
  // Told of every failed statement or transaction, with SQLite's extended result code.
  void NoteError(int extended_code) const {
    if (on_error_) on_error_(extended_code);
  }

  // The prepared statement for `sql`; *cached says whether it is the cache's (else a fresh
  // one, because the cache's is in use). Give it back with Release.
  sqlite3_stmt* Acquire(const char* sql, bool* cached, int* rc) {
    auto [it, inserted] = cached_.try_emplace(sql);
    *cached = !it->second.in_use;
    if (!*cached) {
      sqlite3_stmt* fresh = nullptr;
      *rc = sqlite3_prepare_v2(db_, sql, -1, &fresh, nullptr);
      return fresh;
    }
    if (inserted) {
      *rc = sqlite3_prepare_v3(db_, sql, -1, SQLITE_PREPARE_PERSISTENT, &it->second.stmt,
                               nullptr);
      if (*rc != SQLITE_OK) {
        sqlite3_finalize(it->second.stmt);
        cached_.erase(it);
        *cached = false;
        return nullptr;
      }
    }
    *rc = SQLITE_OK;
    it->second.in_use = true;
    return it->second.stmt;
  }

  void Release(const char* sql, sqlite3_stmt* stmt, bool cached) {
    if (!cached) {
      sqlite3_finalize(stmt);
      return;
    }
    sqlite3_reset(stmt);
    sqlite3_clear_bindings(stmt);
    cached_[sql].in_use = false;
  }

 private:
  struct Entry {
    sqlite3_stmt* stmt = nullptr;
    bool in_use = false;
  };
  sqlite3* db_;
  std::function<void(int)> on_error_;
  std::map<const char*, Entry> cached_;  // Keyed by the SQL literal's address.
};

}  // namespace journal_internal

namespace {

using journal_internal::StatementCache;

// One statement of the cache below, reset and unbound when the Stmt goes out of scope.
class Stmt {
 public:
  Stmt(StatementCache& cache, const char* sql) : cache_(cache), sql_(sql), db_(cache.db()) {
    stmt_ = cache_.Acquire(sql, &cached_, &rc_);
  }
  ~Stmt() { cache_.Release(sql_, stmt_, cached_); }
  bool ok() const { return rc_ == SQLITE_OK; }
  Stmt& Bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& BindBlob(int i, const std::string& v) {
    sqlite3_bind_blob(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& Bind(int i, int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Stmt& Bind(int i, double v) {
    sqlite3_bind_double(stmt_, i, v);
    return *this;
  }
  // SQLITE_ROW, SQLITE_DONE or an error code.
  int Step() { return rc_ = sqlite3_step(stmt_); }
  std::string Text(int col) const {
    const unsigned char* p = sqlite3_column_text(stmt_, col);
    return p ? std::string(reinterpret_cast<const char*>(p), sqlite3_column_bytes(stmt_, col))
             : std::string();
  }
  std::string Blob(int col) const {
    const void* p = sqlite3_column_blob(stmt_, col);
    return p ? std::string(static_cast<const char*>(p), sqlite3_column_bytes(stmt_, col))
             : std::string();
  }
  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Real(int col) const { return sqlite3_column_double(stmt_, col); }
  absl::Status Error(absl::string_view what) const {
    cache_.NoteError(sqlite3_extended_errcode(db_));
    return absl::InternalError(absl::StrCat("journal: ", what, ": ", sqlite3_errmsg(db_)));
  }

 private:
  StatementCache& cache_;
  const char* sql_;
  bool cached_ = false;
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  int rc_;
};

// Runs `body` inside BEGIN IMMEDIATE ... COMMIT, rolling back on error.
template <typename Body>
auto InTransaction(StatementCache& cache, Body body) -> decltype(body(cache)) {
  sqlite3* db = cache.db();
  char* err = nullptr;
  if (sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, &err) != SQLITE_OK) {
    cache.NoteError(sqlite3_extended_errcode(db));
    std::string msg = err ? err : "begin failed";
    sqlite3_free(err);
    return absl::InternalError(absl::StrCat("journal: begin: ", msg));
  }
  auto result = body(cache);
  if (!result.ok()) {
    sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
    return result;
  }
  if (sqlite3_exec(db, "COMMIT", nullptr, nullptr, &err) != SQLITE_OK) {
    cache.NoteError(sqlite3_extended_errcode(db));
    std::string msg = err ? err : "commit failed";
    sqlite3_free(err);
    sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
    return absl::InternalError(absl::StrCat("journal: commit: ", msg));
  }
  return result;
}

// Longest episodes first (most refinements allowed, then most actions), so a sweep does not
// end with one worker on a long episode while the others idle. Results keep plan order.
int64_t Priority(const v1::EpisodeSpec& e) {
  return static_cast<int64_t>(e.iteration_cap()) * 1000 + e.task().ground_truth_size();
}

int MaxAttempts(const v1::SweepSpec& spec) {
  return spec.max_attempts() > 0 ? spec.max_attempts() : 3;
}

}  // namespace

namespace {

// Stores the result's summary — the result without its iterations' contents (their numbers
// kept) — beside it, so that listing 10 000 episodes does not read every trace.
absl::Status PutSummary(journal_internal::StatementCache& statements,
                        const v1::EpisodeResult& result, const std::string& sweep_id,
                        int64_t seq) {
  v1::EpisodeResult summary = result;
  for (v1::IterationRecord& record : *summary.mutable_iterations()) {
    const int iteration = record.iteration();
    record.Clear();
    record.set_iteration(iteration);
  }
  Stmt q(statements, "INSERT OR REPLACE INTO result_summaries(episode_id, sweep_id, seq, summary) "
                     "VALUES(?,?,?,?)");
  q.Bind(1, result.episode_id()).Bind(2, sweep_id).Bind(3, seq);
  q.BindBlob(4, summary.SerializeAsString());
  if (q.Step() != SQLITE_DONE) return q.Error("insert result summary");
  return absl::OkStatus();
}

// Records an episode whose stored spec does not parse as failed, with a result saying why.
absl::Status FailUnreadableSpec(journal_internal::StatementCache& statements,
                                const std::string& episode_id) {
  const std::string reason = absl::StrCat(
      "journal: the stored spec of episode ", episode_id, " does not parse (corrupt row)");
  base::LogError("journal", "stored episode spec does not parse; recorded failed",
                 {{"episode", episode_id}});
  Stmt q(statements, "SELECT sweep_id, seq, attempts FROM episodes WHERE episode_id=?");
  q.Bind(1, episode_id);
  if (q.Step() != SQLITE_ROW) return q.Error("read unreadable episode");
  const std::string sweep_id = q.Text(0);
  const int64_t seq = q.Int(1);
  v1::EpisodeResult failed;
  failed.set_episode_id(episode_id);
  failed.set_sweep_id(sweep_id);
  failed.set_status(v1::EPISODE_FAILED);
  failed.set_failure_reason(reason);
  failed.set_attempts(static_cast<int>(q.Int(2)));
  Stmt u(statements, "UPDATE episodes SET status=?, lease_id=NULL, failure=? WHERE episode_id=?");
  u.Bind(1, static_cast<int64_t>(kFailed)).Bind(2, reason).Bind(3, episode_id);
  if (u.Step() != SQLITE_DONE) return u.Error("fail unreadable episode");
  Stmt r(statements, "INSERT OR IGNORE INTO results(episode_id, sweep_id, seq, result) "
                     "VALUES(?,?,?,?)");
  r.Bind(1, episode_id).Bind(2, sweep_id).Bind(3, seq);
  r.BindBlob(4, failed.SerializeAsString());
  if (r.Step() != SQLITE_DONE) return r.Error("record unreadable episode");
  return PutSummary(statements, failed, sweep_id, seq);
}

// What the journal stores of a worker's result: a string that is not UTF-8 would store but not
// parse back (and then hide the whole sweep's results), so each bad sequence becomes U+FFFD.
v1::EpisodeResult Storable(const v1::EpisodeResult& result) {
  v1::EpisodeResult stored = result;
  if (base::FirstInvalidUtf8Field(result).empty()) return stored;
  const std::vector<std::string> fields = base::MakeValidUtf8Fields(&stored);
  base::LogWarning("journal", "result held invalid UTF-8; stored with U+FFFD",
                   {{"sweep", result.sweep_id()},
                    {"episode", result.episode_id()},
                    {"fields", absl::StrJoin(fields, ",")}});
  return stored;
}

}  // namespace

absl::StatusOr<std::unique_ptr<Journal>> Journal::Open(const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE |
                                             SQLITE_OPEN_FULLMUTEX, nullptr) != SQLITE_OK) {
    std::string msg = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return absl::UnavailableError(absl::StrCat(path, ": cannot open journal: ", msg));
  }
  std::unique_ptr<Journal> journal(new Journal(db));
  absl::MutexLock lock(&journal->mu_);
  // WAL keeps readers off the writer's back; NORMAL sync is durable across process crashes
  // (what the fault tests kill), which is the failure the journal protects against.
  for (const char* pragma : {"PRAGMA journal_mode=WAL", "PRAGMA synchronous=NORMAL",
                             "PRAGMA busy_timeout=5000", "PRAGMA foreign_keys=ON"}) {
    if (absl::Status s = journal->Exec(pragma); !s.ok()) return s;
  }
  if (absl::Status s = journal->Exec(kSchema); !s.ok()) return s;
  Stmt get(*journal->statements_, "SELECT value FROM meta WHERE key='schema_version'");
  if (get.Step() == SQLITE_ROW) {
    const std::string version = get.Text(0);
    if (version != std::to_string(kSchemaVersion)) {
      return absl::FailedPreconditionError(
          absl::StrCat(path, ": journal schema version ", version, "; this build reads ",
                       kSchemaVersion));
    }
  } else {
    Stmt put(*journal->statements_, "INSERT INTO meta(key, value) VALUES('schema_version', ?)");
    put.Bind(1, std::to_string(kSchemaVersion));
    if (put.Step() != SQLITE_DONE) return put.Error("schema version");
  }
  return journal;
}

Journal::Journal(sqlite3* db)
    : path_(sqlite3_db_filename(db, "main") ? sqlite3_db_filename(db, "main") : ""),
      db_(db),
      statements_(std::make_unique<journal_internal::StatementCache>(
          db, [this](int code) { NoteError(code); })) {}

void Journal::NoteError(int extended_code) {
  const char* kind = nullptr;
  switch (extended_code & 0xff) {
    case SQLITE_FULL: kind = "disk full"; break;
    case SQLITE_IOERR: kind = "I/O error"; break;
    case SQLITE_READONLY: kind = "read-only storage"; break;
    case SQLITE_CANTOPEN: kind = "cannot open a file"; break;
    case SQLITE_PERM: kind = "permission denied"; break;
    default: return;  // Not the storage's fault (a constraint, a busy lock, a bug).
  }
  absl::MutexLock lock(&storage_mu_);
  if (!storage_error_.ok()) return;
  storage_error_ = absl::UnavailableError(
      absl::StrCat(kind, " writing ", path_, ": ", sqlite3_errstr(extended_code)));
}

absl::Status Journal::StorageError() {
  absl::MutexLock lock(&storage_mu_);
  return storage_error_;
}

Journal::~Journal() {
  absl::MutexLock lock(&mu_);
  statements_.reset();
  sqlite3_close(db_);
}

absl::Status Journal::Exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : "error";
    sqlite3_free(err);
    return absl::InternalError(absl::StrCat("journal: ", msg));
  }
  return absl::OkStatus();
}

absl::Status Journal::CreateSweep(const std::string& sweep_id, const v1::SweepSpec& spec,
                                  const std::vector<v1::EpisodeSpec>& episodes, absl::Time now) {
  // Checked before anything is stored: a string that is not UTF-8 stores, but never parses
  // back, and the sweep would then fail every lease.
  if (const std::string field = base::FirstInvalidUtf8Field(spec); !field.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("sweep spec field ", field, " is not valid UTF-8"));
  }
  for (const v1::EpisodeSpec& e : episodes) {
    if (const std::string field = base::FirstInvalidUtf8Field(e); !field.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "task ", e.task().id(), " (suite ", e.suite(), "): field ", field,
          " of its episode spec is not valid UTF-8; fix the task file"));
    }
  }
  absl::MutexLock lock(&mu_);
  return InTransaction(*statements_, [&](StatementCache& statements) -> absl::Status {
    Stmt exists(statements, "SELECT 1 FROM sweeps WHERE sweep_id=?");
    exists.Bind(1, sweep_id);
    if (exists.Step() == SQLITE_ROW) {
      return absl::AlreadyExistsError(absl::StrCat("sweep ", sweep_id, " exists"));
    }
    Stmt seq(statements, "SELECT COALESCE(MAX(seq), 0) + 1 FROM sweeps");
    seq.Step();
    Stmt ins(statements,
             "INSERT INTO sweeps(sweep_id, seq, spec, state, submitted_at) VALUES(?,?,?,?,?)");
    ins.Bind(1, sweep_id).Bind(2, seq.Int(0)).BindBlob(3, spec.SerializeAsString());
    ins.Bind(4, static_cast<int64_t>(v1::SWEEP_RUNNING)).Bind(5, ColumnSeconds(now));
    if (ins.Step() != SQLITE_DONE) return ins.Error("insert sweep");
    for (size_t i = 0; i < episodes.size(); ++i) {
      Stmt e(statements, "INSERT INTO episodes(episode_id, sweep_id, seq, spec, status, priority) "
                  "VALUES(?,?,?,?,?,?)");
      e.Bind(1, episodes[i].episode_id()).Bind(2, sweep_id).Bind(3, static_cast<int64_t>(i));
      e.BindBlob(4, episodes[i].SerializeAsString()).Bind(5, static_cast<int64_t>(kPending));
      e.Bind(6, Priority(episodes[i]));
      if (e.Step() != SQLITE_DONE) return e.Error("insert episode");
    }
    return absl::OkStatus();
  });
}

absl::StatusOr<SweepRow> Journal::GetSweep(const std::string& sweep_id) {
  absl::StatusOr<std::vector<SweepRow>> all = ListSweeps();
  if (!all.ok()) return all.status();
  for (SweepRow& row : *all) {
    if (row.sweep_id == sweep_id) return std::move(row);
  }
  return absl::NotFoundError(absl::StrCat("unknown sweep id '", sweep_id, "'"));
}

absl::StatusOr<std::vector<SweepRow>> Journal::ListSweeps() {
  absl::MutexLock lock(&mu_);
  Stmt q(*statements_, "SELECT sweep_id, spec, state, submitted_at, finished_at FROM sweeps ORDER BY seq");
  std::vector<SweepRow> rows;
  while (q.Step() == SQLITE_ROW) {
    SweepRow row;
    row.sweep_id = q.Text(0);
    if (!row.spec.ParseFromString(q.Blob(1))) return q.Error("corrupt sweep spec");
    row.state = static_cast<v1::SweepState>(q.Int(2));
    row.submitted_at = TimeOfColumn(q.Real(3));
    row.finished_at = TimeOfColumn(q.Real(4));
    rows.push_back(std::move(row));
  }
  return rows;
}

absl::StatusOr<SweepCounts> Journal::Counts(const std::string& sweep_id) {
  absl::MutexLock lock(&mu_);
  return CountsLocked(sweep_id);
}

absl::StatusOr<std::vector<std::pair<std::string, int>>> Journal::FailureCounts(
    const std::string& sweep_id) {
  // The episode loop prefixes a failed call with where it happened; the cause is what a user
  // needs to see counted, so that one missing key reads as one line, not one per task.
  static const std::regex* const where =
      new std::regex(R"(^(generator|evaluator) call of iteration [0-9]+ \(task [^)]*\): )");
  std::map<std::string, int> counts;
  {
    absl::MutexLock lock(&mu_);
    Stmt q(*statements_, "SELECT failure, COUNT(*) FROM episodes WHERE status=? AND sweep_id=? "
                         "GROUP BY failure");
    q.Bind(1, static_cast<int64_t>(kFailed)).Bind(2, sweep_id);
    while (q.Step() == SQLITE_ROW) {
      counts[std::regex_replace(q.Text(0), *where, "$1 call: ")] += static_cast<int>(q.Int(1));
    }
  }
  std::vector<std::pair<std::string, int>> out(counts.begin(), counts.end());
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  return out;
}

absl::StatusOr<SweepCounts> Journal::CountsLocked(const std::string& sweep_id) {
  // One range of the status index per status, instead of a scan of every sweep's episodes.
  Stmt q(*statements_, "SELECT status, COUNT(*) FROM episodes WHERE status IN (?,?,?,?,?) "
                       "AND sweep_id=? GROUP BY status");
  int i = 1;
  for (int status : {kPending, kRunning, kDone, kFailed, kCancelled}) {
    q.Bind(i++, static_cast<int64_t>(status));
  }
  q.Bind(i, sweep_id);
  SweepCounts c;
  while (q.Step() == SQLITE_ROW) {
    const int n = static_cast<int>(q.Int(1));
    c.total += n;
    switch (q.Int(0)) {
      case kPending: c.pending = n; break;
      case kRunning: c.running = n; break;
      case kDone: c.done = n; break;
      case kFailed: c.failed = n; break;
      case kCancelled: c.cancelled = n; break;
    }
  }
  return c;
}

absl::StatusOr<std::vector<LeaseRow>> Journal::Lease(const std::string& worker_id, int max,
                                                     absl::Time now, absl::Duration ttl) {
  absl::MutexLock lock(&mu_);
  return InTransaction(*statements_, [&](StatementCache& statements) -> absl::StatusOr<std::vector<LeaseRow>> {
    // Expired leases: the attempt is lost. Re-queue, or fail past the attempt limit.
    {
      Stmt expired(statements,
                   "SELECT e.episode_id, e.attempts, s.spec FROM episodes e JOIN sweeps s "
                   "USING(sweep_id) WHERE e.status=? AND e.lease_expires < ?");
      expired.Bind(1, static_cast<int64_t>(kRunning)).Bind(2, ColumnSeconds(now));
      std::vector<std::pair<std::string, bool>> changes;  // (episode, give up)
      while (expired.Step() == SQLITE_ROW) {
        v1::SweepSpec spec;
        spec.ParseFromString(expired.Blob(2));
        changes.emplace_back(expired.Text(0), expired.Int(1) >= MaxAttempts(spec));
      }
      for (const auto& [episode_id, give_up] : changes) {
        Stmt u(statements, "UPDATE episodes SET status=?, lease_id=NULL, failure=? WHERE episode_id=?");
        u.Bind(1, static_cast<int64_t>(give_up ? kFailed : kPending));
        u.Bind(2, std::string(give_up ? "lease expired on every attempt" : "lease expired"));
        u.Bind(3, episode_id);
        if (u.Step() != SQLITE_DONE) return u.Error("expire lease");
        if (give_up) {
          Stmt spec_q(statements, "SELECT spec, sweep_id, seq, attempts FROM episodes WHERE episode_id=?");
          spec_q.Bind(1, episode_id);
          spec_q.Step();
          v1::EpisodeResult failed;
          failed.set_episode_id(episode_id);
          failed.set_sweep_id(spec_q.Text(1));
          failed.set_status(v1::EPISODE_FAILED);
          failed.set_failure_reason("lease expired on every attempt (worker lost)");
          failed.set_attempts(static_cast<int>(spec_q.Int(3)));
          Stmt r(statements, "INSERT OR IGNORE INTO results(episode_id, sweep_id, seq, result) "
                      "VALUES(?,?,?,?)");
          r.Bind(1, episode_id).Bind(2, spec_q.Text(1)).Bind(3, spec_q.Int(2));
          r.BindBlob(4, failed.SerializeAsString());
          if (r.Step() != SQLITE_DONE) return r.Error("record failed episode");
          if (absl::Status s = PutSummary(statements, failed, spec_q.Text(1), spec_q.Int(2));
              !s.ok()) {
            return s;
          }
        }
      }
    }
    // Round-robin over running sweeps, oldest first, one episode per sweep per round.
    std::vector<std::string> sweeps;
    {
      // Per sweep, one index probe: a join from the pending episodes would visit every one.
      Stmt q(statements, "SELECT s.sweep_id FROM sweeps s WHERE s.state=? AND EXISTS("
                           "SELECT 1 FROM episodes e WHERE e.status=? AND e.sweep_id=s.sweep_id) "
                           "ORDER BY s.seq");
      q.Bind(1, static_cast<int64_t>(v1::SWEEP_RUNNING)).Bind(2, static_cast<int64_t>(kPending));
      while (q.Step() == SQLITE_ROW) sweeps.push_back(q.Text(0));
    }
    std::map<std::string, std::vector<std::pair<std::string, std::string>>> queue;
    for (const std::string& sweep : sweeps) {
      Stmt q(statements, "SELECT episode_id, spec FROM episodes WHERE sweep_id=? AND status=? "
                  "ORDER BY priority DESC, seq LIMIT ?");
      q.Bind(1, sweep).Bind(2, static_cast<int64_t>(kPending)).Bind(3, static_cast<int64_t>(max));
      while (q.Step() == SQLITE_ROW) queue[sweep].emplace_back(q.Text(0), q.Blob(1));
    }
    std::vector<LeaseRow> leases;
    std::map<std::string, size_t> next;
    while (static_cast<int>(leases.size()) < max) {
      bool any = false;
      for (const std::string& sweep : sweeps) {
        if (static_cast<int>(leases.size()) >= max) break;
        size_t& k = next[sweep];
        if (k >= queue[sweep].size()) continue;
        any = true;
        const auto& [episode_id, blob] = queue[sweep][k++];
        v1::EpisodeSpec episode;
        if (!episode.ParseFromString(blob)) {
          // Fails this episode alone; the others, of this sweep and every other, go on.
          if (absl::Status s = FailUnreadableSpec(statements, episode_id); !s.ok()) return s;
          continue;
        }
        Stmt u(statements, "UPDATE episodes SET status=?, attempts=attempts+1, worker_id=?, "
                    "lease_expires=?, lease_id=episode_id || '-a' || (attempts+1) "
                    "WHERE episode_id=? RETURNING lease_id, attempts");
        u.Bind(1, static_cast<int64_t>(kRunning)).Bind(2, worker_id);
        u.Bind(3, ColumnSeconds(now + ttl));
        u.Bind(4, episode_id);
        if (u.Step() != SQLITE_ROW) return u.Error("lease episode");
        LeaseRow row;
        row.lease_id = u.Text(0);
        row.worker_id = worker_id;
        row.expires_at = now + ttl;
        row.episode = std::move(episode);
        row.episode.set_attempt(static_cast<int>(u.Int(1)));
        leases.push_back(std::move(row));
      }
      if (!any) break;
    }
    return leases;
  });
}

absl::StatusOr<std::vector<std::string>> Journal::Heartbeat(
    const std::string& worker_id, const std::vector<std::string>& lease_ids, absl::Time now,
    absl::Duration ttl) {
  absl::MutexLock lock(&mu_);
  return InTransaction(*statements_, [&](StatementCache& statements) -> absl::StatusOr<std::vector<std::string>> {
    std::vector<std::string> lost;
    for (const std::string& lease_id : lease_ids) {
      Stmt u(statements, "UPDATE episodes SET lease_expires=? WHERE lease_id=? AND status=? AND "
                  "worker_id=?");
      u.Bind(1, ColumnSeconds(now + ttl)).Bind(2, lease_id).Bind(3, static_cast<int64_t>(kRunning));
      u.Bind(4, worker_id);
      if (u.Step() != SQLITE_DONE) return u.Error("heartbeat");
      if (sqlite3_changes(statements.db()) == 0) lost.push_back(lease_id);
    }
    return lost;
  });
}

absl::StatusOr<CommitOutcome> Journal::Commit(const std::string& lease_id,
                                              const v1::EpisodeResult& result, absl::Time now) {
  (void)now;
  absl::MutexLock lock(&mu_);
  return InTransaction(*statements_, [&](StatementCache& statements) -> absl::StatusOr<CommitOutcome> {
    Stmt q(statements, "SELECT e.sweep_id, e.seq, e.status, e.lease_id, e.attempts, s.spec "
                "FROM episodes e JOIN sweeps s USING(sweep_id) WHERE e.episode_id=?");
    q.Bind(1, result.episode_id());
    if (q.Step() != SQLITE_ROW) return CommitOutcome::kUnknownLease;
    const std::string sweep_id = q.Text(0);
    const int64_t seq = q.Int(1);
    const int64_t status = q.Int(2);
    const std::string current_lease = q.Text(3);
    const int64_t attempts = q.Int(4);
    v1::SweepSpec spec;
    spec.ParseFromString(q.Blob(5));
    if (status == kDone || status == kFailed || status == kCancelled) {
      return CommitOutcome::kDuplicate;
    }
    if (result.status() == v1::EPISODE_DONE) {
      // A late report from an expired lease still carries a valid result: the episode is
      // deterministic, so the first result to arrive is the result.
      v1::EpisodeResult stored = Storable(result);
      stored.set_attempts(static_cast<int>(attempts));
      Stmt r(statements, "INSERT INTO results(episode_id, sweep_id, seq, result) VALUES(?,?,?,?)");
      r.Bind(1, result.episode_id()).Bind(2, sweep_id).Bind(3, seq);
      r.BindBlob(4, stored.SerializeAsString());
      if (r.Step() != SQLITE_DONE) return r.Error("insert result");
      if (absl::Status s = PutSummary(statements, stored, sweep_id, seq); !s.ok()) return s;
      Stmt u(statements, "UPDATE episodes SET status=?, lease_id=NULL WHERE episode_id=?");
      u.Bind(1, static_cast<int64_t>(kDone)).Bind(2, result.episode_id());
      if (u.Step() != SQLITE_DONE) return u.Error("close lease");
      return CommitOutcome::kAccepted;
    }
    // A failed attempt. Only the current lease may fail the episode.
    if (current_lease != lease_id) return CommitOutcome::kDuplicate;
    const bool give_up = attempts >= MaxAttempts(spec);
    if (give_up) {
      v1::EpisodeResult stored = Storable(result);
      stored.set_status(v1::EPISODE_FAILED);
      stored.set_attempts(static_cast<int>(attempts));
      Stmt r(statements, "INSERT INTO results(episode_id, sweep_id, seq, result) VALUES(?,?,?,?)");
      r.Bind(1, result.episode_id()).Bind(2, sweep_id).Bind(3, seq);
      r.BindBlob(4, stored.SerializeAsString());
      if (r.Step() != SQLITE_DONE) return r.Error("insert failed result");
      if (absl::Status s = PutSummary(statements, stored, sweep_id, seq); !s.ok()) return s;
    }
    Stmt u(statements, "UPDATE episodes SET status=?, lease_id=NULL, failure=? WHERE episode_id=?");
    u.Bind(1, static_cast<int64_t>(give_up ? kFailed : kPending));
    u.Bind(2, base::ToValidUtf8(result.failure_reason()));
    u.Bind(3, result.episode_id());
    if (u.Step() != SQLITE_DONE) return u.Error("record attempt");
    return give_up ? CommitOutcome::kFailed : CommitOutcome::kRetry;
  });
}

absl::StatusOr<int> Journal::Resume(const std::string& sweep_id) {
  absl::MutexLock lock(&mu_);
  return InTransaction(*statements_, [&](StatementCache& statements) -> absl::StatusOr<int> {
    Stmt state(statements, "SELECT state FROM sweeps WHERE sweep_id=?");
    state.Bind(1, sweep_id);
    if (state.Step() != SQLITE_ROW) {
      return absl::NotFoundError(absl::StrCat("unknown sweep id '", sweep_id, "'"));
    }
    const int64_t current = state.Int(0);
    if (current == v1::SWEEP_RUNNING) return 0;
    if (current != v1::SWEEP_CANCELLED) {
      return absl::FailedPreconditionError(
          absl::StrCat("sweep ", sweep_id, " is not cancelled; only a cancelled sweep resumes"));
    }
    Stmt u(statements, "UPDATE episodes SET status=? WHERE sweep_id=? AND status=?");
    u.Bind(1, static_cast<int64_t>(kPending)).Bind(2, sweep_id);
    u.Bind(3, static_cast<int64_t>(kCancelled));
    if (u.Step() != SQLITE_DONE) return u.Error("resume");
    const int n = sqlite3_changes(statements.db());
    Stmt s(statements, "UPDATE sweeps SET state=?, finished_at=0 WHERE sweep_id=?");
    s.Bind(1, static_cast<int64_t>(v1::SWEEP_RUNNING)).Bind(2, sweep_id);
    if (s.Step() != SQLITE_DONE) return s.Error("resume sweep");
    return n;
  });
}

absl::StatusOr<int> Journal::ReleaseLeases(const std::string& worker_id) {
  absl::MutexLock lock(&mu_);
  return InTransaction(*statements_, [&](StatementCache& statements) -> absl::StatusOr<int> {
    Stmt u(statements, "UPDATE episodes SET status=?, lease_id=NULL, "
                         "attempts=MAX(attempts-1, 0) WHERE status=? AND worker_id=?");
    u.Bind(1, static_cast<int64_t>(kPending)).Bind(2, static_cast<int64_t>(kRunning));
    u.Bind(3, worker_id);
    if (u.Step() != SQLITE_DONE) return u.Error("release leases");
    return sqlite3_changes(statements.db());
  });
}

absl::StatusOr<int> Journal::Cancel(const std::string& sweep_id, absl::Time now) {
  absl::MutexLock lock(&mu_);
  return InTransaction(*statements_, [&](StatementCache& statements) -> absl::StatusOr<int> {
    Stmt exists(statements, "SELECT state FROM sweeps WHERE sweep_id=?");
    exists.Bind(1, sweep_id);
    if (exists.Step() != SQLITE_ROW) {
      return absl::NotFoundError(absl::StrCat("unknown sweep id '", sweep_id, "'"));
    }
    Stmt u(statements, "UPDATE episodes SET status=? WHERE sweep_id=? AND status=?");
    u.Bind(1, static_cast<int64_t>(kCancelled)).Bind(2, sweep_id);
    u.Bind(3, static_cast<int64_t>(kPending));
    if (u.Step() != SQLITE_DONE) return u.Error("cancel");
    const int n = sqlite3_changes(statements.db());
    Stmt s(statements, "UPDATE sweeps SET state=?, finished_at=? WHERE sweep_id=? AND state=?");
    s.Bind(1, static_cast<int64_t>(v1::SWEEP_CANCELLED)).Bind(2, ColumnSeconds(now));
    s.Bind(3, sweep_id);
    s.Bind(4, static_cast<int64_t>(v1::SWEEP_RUNNING));
    if (s.Step() != SQLITE_DONE) return s.Error("cancel sweep");
    return n;
  });
}

absl::StatusOr<bool> Journal::FinishIfComplete(const std::string& sweep_id, absl::Time now) {
  absl::MutexLock lock(&mu_);
  absl::StatusOr<SweepCounts> c = CountsLocked(sweep_id);
  if (!c.ok()) return c.status();
  if (c->pending > 0 || c->running > 0) return false;
  Stmt s(*statements_, "UPDATE sweeps SET state=?, finished_at=? WHERE sweep_id=? AND state=?");
  s.Bind(1, static_cast<int64_t>(v1::SWEEP_DONE)).Bind(2, ColumnSeconds(now)).Bind(3, sweep_id);
  s.Bind(4, static_cast<int64_t>(v1::SWEEP_RUNNING));
  if (s.Step() != SQLITE_DONE) return s.Error("finish sweep");
  return true;
}

absl::StatusOr<std::vector<v1::EpisodeSpec>> Journal::Episodes(const std::string& sweep_id) {
  absl::MutexLock lock(&mu_);
  Stmt q(*statements_, "SELECT spec, episode_id FROM episodes WHERE sweep_id=? ORDER BY seq");
  q.Bind(1, sweep_id);
  std::vector<v1::EpisodeSpec> out;
  while (q.Step() == SQLITE_ROW) {
    v1::EpisodeSpec e;
    if (!e.ParseFromString(q.Blob(0))) {
      // A damaged row keeps its place under its id, so listings and reports still cover the
      // sweep; leasing fails that episode with the reason (FailUnreadableSpec).
      e.Clear();
      e.set_episode_id(q.Text(1));
      e.set_sweep_id(sweep_id);
    }
    out.push_back(std::move(e));
  }
  return out;
}

absl::StatusOr<std::vector<EpisodeState>> Journal::EpisodeStates(const std::string& sweep_id) {
  absl::MutexLock lock(&mu_);
  Stmt q(*statements_,
         "SELECT episode_id, status, attempts, failure, IFNULL(worker_id, '') FROM episodes "
         "WHERE sweep_id=? ORDER BY seq");
  q.Bind(1, sweep_id);
  std::vector<EpisodeState> out;
  while (q.Step() == SQLITE_ROW) {
    EpisodeState e;
    e.episode_id = q.Text(0);
    const int64_t status = q.Int(1);
    if (!v1::EpisodeStatus_IsValid(static_cast<int>(status))) {
      return absl::DataLossError(
          absl::StrCat("journal: episode ", e.episode_id, " has unknown status ", status));
    }
    e.status = static_cast<v1::EpisodeStatus>(status);
    e.attempts = static_cast<int>(q.Int(2));
    e.failure = q.Text(3);
    e.worker_id = q.Text(4);
    out.push_back(std::move(e));
  }
  return out;
}

namespace {

// Reads the summary fields of a serialized EpisodeResult, skipping its iterations unparsed. The
// field numbers are EpisodeResult's (farm.proto); the test compares this with a full parse.
bool ParseResultSummary(const std::string& blob, ResultSummary* out) {
  using google::protobuf::internal::WireFormatLite;
  google::protobuf::io::CodedInputStream in(reinterpret_cast<const uint8_t*>(blob.data()),
                                            static_cast<int>(blob.size()));
  for (uint32_t tag = in.ReadTag(); tag != 0; tag = in.ReadTag()) {
    const int field = WireFormatLite::GetTagFieldNumber(tag);
    const auto wire = WireFormatLite::GetTagWireType(tag);
    if (field == v1::EpisodeResult::kEpisodeIdFieldNumber &&
        wire == WireFormatLite::WIRETYPE_LENGTH_DELIMITED) {
      if (!WireFormatLite::ReadString(&in, &out->episode_id)) return false;
    } else if (field == v1::EpisodeResult::kStatusFieldNumber &&
               wire == WireFormatLite::WIRETYPE_VARINT) {
      uint32_t status = 0;
      if (!in.ReadVarint32(&status)) return false;
      out->status = static_cast<v1::EpisodeStatus>(status);
    } else if (field == v1::EpisodeResult::kIterationsFieldNumber &&
               wire == WireFormatLite::WIRETYPE_LENGTH_DELIMITED) {
      // Only IterationRecord.iteration (field 1; absent when 0) is read; the rest is skipped.
      uint32_t length = 0;
      if (!in.ReadVarint32(&length)) return false;
      const auto limit = in.PushLimit(static_cast<int>(length));
      uint32_t iteration = 0;
      for (uint32_t inner = in.ReadTag(); inner != 0; inner = in.ReadTag()) {
        if (WireFormatLite::GetTagFieldNumber(inner) == v1::IterationRecord::kIterationFieldNumber &&
            WireFormatLite::GetTagWireType(inner) == WireFormatLite::WIRETYPE_VARINT) {
          if (!in.ReadVarint32(&iteration)) return false;
        } else if (!WireFormatLite::SkipField(&in, inner)) {
          return false;
        }
      }
      if (!in.ConsumedEntireMessage()) return false;
      in.PopLimit(limit);
      out->iterations.push_back(static_cast<int>(iteration));
    } else if (field == v1::EpisodeResult::kCapsFieldNumber &&
               wire == WireFormatLite::WIRETYPE_LENGTH_DELIMITED) {
      if (!WireFormatLite::ReadMessage(&in, &out->caps.emplace_back())) return false;
    } else if (field == v1::EpisodeResult::kFailureReasonFieldNumber &&
               wire == WireFormatLite::WIRETYPE_LENGTH_DELIMITED) {
      if (!WireFormatLite::ReadString(&in, &out->failure_reason)) return false;
    } else if (!WireFormatLite::SkipField(&in, tag)) {
      return false;
    }
  }
  return in.ConsumedEntireMessage();
}

}  // namespace

absl::StatusOr<std::vector<ResultSummary>> Journal::ResultSummaries(const std::string& sweep_id) {
  absl::MutexLock lock(&mu_);
  // A result journalled before summaries existed is summarised from the whole result.
  Stmt q(*statements_,
         "SELECT IFNULL(s.summary, r.result), r.episode_id FROM results r LEFT JOIN "
         "result_summaries s ON s.episode_id = r.episode_id WHERE r.sweep_id=? ORDER BY r.seq");
  q.Bind(1, sweep_id);
  std::vector<ResultSummary> out;
  while (q.Step() == SQLITE_ROW) {
    ResultSummary summary;
    if (!ParseResultSummary(q.Blob(0), &summary)) {
      const v1::EpisodeResult unreadable = UnreadableResult(q.Text(1), sweep_id);
      summary = ResultSummary();
      summary.episode_id = unreadable.episode_id();
      summary.status = unreadable.status();
      summary.failure_reason = unreadable.failure_reason();
    }
    out.push_back(std::move(summary));
  }
  return out;
}

absl::StatusOr<std::optional<v1::EpisodeResult>> Journal::Result(const std::string& episode_id) {
  absl::MutexLock lock(&mu_);
  Stmt q(*statements_, "SELECT result FROM results WHERE episode_id=?");
  q.Bind(1, episode_id);
  if (q.Step() != SQLITE_ROW) return std::nullopt;
  v1::EpisodeResult r;
  if (!r.ParseFromString(q.Blob(0))) {
    return absl::DataLossError(absl::StrCat("journal: corrupt result of episode ", episode_id));
  }
  return r;
}

absl::StatusOr<std::vector<v1::EpisodeResult>> Journal::Results(const std::string& sweep_id) {
  absl::MutexLock lock(&mu_);
  Stmt q(*statements_, "SELECT result, episode_id FROM results WHERE sweep_id=? ORDER BY seq");
  q.Bind(1, sweep_id);
  std::vector<v1::EpisodeResult> out;
  int rc;
  while ((rc = q.Step()) == SQLITE_ROW) {
    v1::EpisodeResult r;
    if (!r.ParseFromString(q.Blob(0))) r = UnreadableResult(q.Text(1), sweep_id);
    out.push_back(std::move(r));
  }
  if (rc != SQLITE_DONE) return q.Error("read results");
  return out;
}

v1::EpisodeResult Journal::UnreadableResult(const std::string& episode_id,
                                            const std::string& sweep_id) {
  v1::EpisodeResult r;
  r.set_episode_id(episode_id);
  r.set_sweep_id(sweep_id);
  r.set_status(v1::EPISODE_FAILED);
  r.set_failure_reason(absl::StrCat("journal: the stored result of episode ", episode_id,
                                    " does not parse (corrupt row)"));
  if (reported_unreadable_.insert(episode_id).second) {
    base::LogError("journal", "stored episode result does not parse; counted as failed",
                   {{"sweep", sweep_id}, {"episode", episode_id}});
  }
  return r;
}

absl::Status Journal::PutReport(const std::string& sweep_id, const std::string& format,
                                const std::string& content) {
  absl::MutexLock lock(&mu_);
  Stmt s(*statements_, "INSERT OR REPLACE INTO reports(sweep_id, format, content) VALUES(?,?,?)");
  s.Bind(1, sweep_id).Bind(2, format).BindBlob(3, content);
  if (s.Step() != SQLITE_DONE) return s.Error("store report");
  return absl::OkStatus();
}

absl::StatusOr<std::string> Journal::GetReport(const std::string& sweep_id,
                                               const std::string& format) {
  absl::MutexLock lock(&mu_);
  Stmt q(*statements_, "SELECT content FROM reports WHERE sweep_id=? AND format=?");
  q.Bind(1, sweep_id).Bind(2, format);
  if (q.Step() != SQLITE_ROW) {
    return absl::NotFoundError(
        absl::StrCat("no '", format, "' report for sweep '", sweep_id, "' (is it finished?)"));
  }
  return q.Blob(0);
}

}  // namespace uavfarm::coordinator
