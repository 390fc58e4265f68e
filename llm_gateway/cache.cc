#include "llm_gateway/cache.h"

#include <sqlite3.h>
#include <sys/stat.h>

#include "absl/cleanup/cleanup.h"
#include "absl/strings/str_cat.h"
#include "llm_gateway/log.h"

namespace uavfarm::gateway {
namespace {

// Version 2 added finish_reason, version 3 provider_json (each as the last column, so SELECT *
// lines up with a migrated table).
constexpr int kSchemaVersion = 3;

constexpr char kSchema[] = R"sql(
CREATE TABLE IF NOT EXISTS responses (
  key TEXT PRIMARY KEY,
  profile TEXT NOT NULL,
  sweep_id TEXT NOT NULL,
  key_material TEXT NOT NULL,
  model TEXT NOT NULL,
  content BLOB NOT NULL,
  prompt_tokens INTEGER NOT NULL,
  completion_tokens INTEGER NOT NULL,
  reasoning_tokens INTEGER NOT NULL,
  cost_usd REAL NOT NULL,
  latency_s REAL NOT NULL,
  finish_reason TEXT NOT NULL DEFAULT '',
  provider_json BLOB NOT NULL DEFAULT ''
);
CREATE INDEX IF NOT EXISTS responses_sweep ON responses(sweep_id);
CREATE TABLE IF NOT EXISTS sweep_spend (
  sweep_id TEXT PRIMARY KEY,
  committed_usd REAL NOT NULL
);
)sql";

absl::Status SqlError(sqlite3* db, absl::string_view what) {
  return absl::InternalError(absl::StrCat("response cache: ", what, ": ", sqlite3_errmsg(db)));
}

bool FileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// Statement with RAII finalize.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) { rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr); }
  ~Statement() { sqlite3_finalize(stmt_); }
  bool ok() const { return rc_ == SQLITE_OK; }
  sqlite3_stmt* get() { return stmt_; }

 private:
  sqlite3_stmt* stmt_ = nullptr;
  int rc_;
};

absl::StatusOr<sqlite3*> OpenDb(const std::string& path, int flags) {
  sqlite3* db = nullptr;
  const std::string name = path.empty() ? ":memory:" : path;
  if (sqlite3_open_v2(name.c_str(), &db, flags, nullptr) != SQLITE_OK) {
    absl::Status s = absl::UnavailableError(absl::StrCat(
        "response cache: cannot open '", name, "': ", db ? sqlite3_errmsg(db) : "out of memory"));
    sqlite3_close(db);
    return s;
  }
  sqlite3_busy_timeout(db, 5000);
  return db;
}

absl::Status ExecOn(sqlite3* db, const std::string& sql) {
  char* error = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    absl::Status s = absl::InternalError(absl::StrCat("response cache: ", error ? error : "?"));
    sqlite3_free(error);
    return s;
  }
  return absl::OkStatus();
}

// Whether `schema`.responses has `column` (false when the table is missing).
absl::StatusOr<bool> HasColumn(sqlite3* db, const std::string& schema, const char* column) {
  Statement st(db, absl::StrCat("PRAGMA ", schema, ".table_info(responses)").c_str());
  if (!st.ok()) return SqlError(db, "table info");
  int rc;
  while ((rc = sqlite3_step(st.get())) == SQLITE_ROW) {
    const unsigned char* name = sqlite3_column_text(st.get(), 1);
    if (name != nullptr && std::string(reinterpret_cast<const char*>(name)) == column) return true;
  }
  if (rc != SQLITE_DONE) return SqlError(db, "table info");
  return false;
}

// The columns of a version 1 entry; version 2 adds finish_reason, version 3 provider_json.
constexpr char kVersion1Columns[] =
    "key, profile, sweep_id, key_material, model, content, prompt_tokens, completion_tokens, "
    "reasoning_tokens, cost_usd, latency_s";

std::string ColumnsOfVersion(int version) {
  std::string columns = kVersion1Columns;
  if (version >= 2) absl::StrAppend(&columns, ", finish_reason");
  if (version >= 3) absl::StrAppend(&columns, ", provider_json");
  return columns;
}

}  // namespace

absl::StatusOr<std::unique_ptr<ResponseCache>> ResponseCache::Open(const std::string& path) {
  absl::StatusOr<sqlite3*> db =
      OpenDb(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX);
  if (!db.ok()) return db.status();
  std::unique_ptr<ResponseCache> cache(new ResponseCache(*db));
  absl::MutexLock lock(&cache->db_mu_);
  // WAL lets other processes read while the gateway writes; NORMAL sync is durable across
  // process crashes, which is what losing a cached response would cost (a repeat call).
  if (!path.empty()) {
    if (absl::Status s = cache->Exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;");
        !s.ok()) {
      return s;
    }
  }
  if (absl::Status s = cache->Exec(kSchema); !s.ok()) return s;
  // A cache written before finish_reason existed keeps its entries; they read as "".
  absl::StatusOr<bool> has_finish = HasColumn(cache->db_, "main", "finish_reason");
  if (!has_finish.ok()) return has_finish.status();
  if (!*has_finish) {
    if (absl::Status s = cache->Exec(
            "ALTER TABLE responses ADD COLUMN finish_reason TEXT NOT NULL DEFAULT ''");
        !s.ok()) {
      return s;
    }
  }
  // Likewise for provider_json (added after finish_reason, so the column order matches).
  absl::StatusOr<bool> has_provider_json = HasColumn(cache->db_, "main", "provider_json");
  if (!has_provider_json.ok()) return has_provider_json.status();
  if (!*has_provider_json) {
    if (absl::Status s = cache->Exec(
            "ALTER TABLE responses ADD COLUMN provider_json BLOB NOT NULL DEFAULT ''");
        !s.ok()) {
      return s;
    }
  }
  if (absl::Status s = cache->Exec(absl::StrCat("PRAGMA user_version=", kSchemaVersion));
      !s.ok()) {
    return s;
  }
  if (absl::Status s = cache->LoadStoredKeys(); !s.ok()) return s;
  cache->writer_ = std::thread([c = cache.get()] { c->WriterLoop(); });
  return cache;
}

ResponseCache::~ResponseCache() {
  if (writer_.joinable()) {
    {
      absl::MutexLock lock(&mu_);
      stop_ = true;
    }
    writer_.join();  // The writer drains pending_ first.
  }
  absl::MutexLock lock(&db_mu_);
  sqlite3_close(db_);
}

absl::Status ResponseCache::LoadStoredKeys() {
  absl::flat_hash_set<std::string> keys;
  Statement st(db_, "SELECT key FROM responses");
  if (!st.ok()) return SqlError(db_, "prepare key list");
  int rc;
  while ((rc = sqlite3_step(st.get())) == SQLITE_ROW) {
    keys.emplace(reinterpret_cast<const char*>(sqlite3_column_text(st.get(), 0)),
                 sqlite3_column_bytes(st.get(), 0));
  }
  if (rc != SQLITE_DONE) return SqlError(db_, "key list");
  absl::MutexLock lock(&mu_);
  stored_ = std::move(keys);
  return absl::OkStatus();
}

void ResponseCache::WriterLoop() {
  while (true) {
    std::vector<std::pair<const std::string*, const Pending*>> batch;
    {
      absl::MutexLock lock(&mu_);
      mu_.Await(absl::Condition(
          +[](ResponseCache* c) ABSL_EXCLUSIVE_LOCKS_REQUIRED(c->mu_) {
            return !c->pending_.empty() || c->stop_;
          },
          this));
      if (pending_.empty()) return;
      for (const auto& [key, entry] : pending_) batch.emplace_back(&key, &entry);
      writing_ = true;
    }
    absl::Status written;
    {
      absl::MutexLock lock(&db_mu_);
      written = WriteBatch(batch);
    }
    if (!written.ok()) {
      // The callers have their answers; a lost entry costs only a repeat call.
      LogLine(base::LogLevel::kWarning, absl::StrCat("cache write of ", batch.size(),
                                                     " entries failed: ", written.message()));
    }
    absl::MutexLock lock(&mu_);
    for (const auto& [key, entry] : batch) {
      if (written.ok()) stored_.insert(*key);
      pending_.erase(pending_.find(*key));  // By iterator: *key lives in the erased node.
    }
    writing_ = false;
  }
}

void ResponseCache::Flush() {
  absl::MutexLock lock(&mu_);
  mu_.Await(absl::Condition(
      +[](ResponseCache* c) ABSL_EXCLUSIVE_LOCKS_REQUIRED(c->mu_) {
        return c->pending_.empty() && !c->writing_;
      },
      this));
}

absl::Status ResponseCache::Exec(const std::string& sql) { return ExecOn(db_, sql); }

absl::StatusOr<std::map<std::string, double>> ResponseCache::LoadSweepSpend() {
  absl::MutexLock lock(&db_mu_);
  std::map<std::string, double> spend;
  Statement st(db_, "SELECT sweep_id, committed_usd FROM sweep_spend");
  if (!st.ok()) return SqlError(db_, "prepare spend list");
  int rc;
  while ((rc = sqlite3_step(st.get())) == SQLITE_ROW) {
    spend[std::string(reinterpret_cast<const char*>(sqlite3_column_text(st.get(), 0)),
                      sqlite3_column_bytes(st.get(), 0))] = sqlite3_column_double(st.get(), 1);
  }
  if (rc != SQLITE_DONE) return SqlError(db_, "spend list");
  return spend;
}

absl::Status ResponseCache::RecordSweepSpend(const std::string& sweep_id, double committed_usd) {
  absl::MutexLock lock(&db_mu_);
  Statement st(db_,
               "INSERT INTO sweep_spend (sweep_id, committed_usd) VALUES (?, ?) "
               "ON CONFLICT(sweep_id) DO UPDATE SET committed_usd = excluded.committed_usd");
  if (!st.ok()) return SqlError(db_, "prepare spend record");
  sqlite3_bind_text(st.get(), 1, sweep_id.data(), static_cast<int>(sweep_id.size()),
                    SQLITE_TRANSIENT);
  sqlite3_bind_double(st.get(), 2, committed_usd);
  if (sqlite3_step(st.get()) != SQLITE_DONE) return SqlError(db_, "spend record");
  return absl::OkStatus();
}

absl::StatusOr<std::optional<v1::CompleteResponse>> ResponseCache::Lookup(const std::string& key) {
  Statement st(db_,
               "SELECT model, content, prompt_tokens, completion_tokens, reasoning_tokens, "
               "cost_usd, latency_s, finish_reason, provider_json FROM responses WHERE key = ?");
  if (!st.ok()) return SqlError(db_, "prepare get");
  sqlite3_bind_text(st.get(), 1, key.data(), static_cast<int>(key.size()), SQLITE_TRANSIENT);
  const int rc = sqlite3_step(st.get());
  if (rc == SQLITE_DONE) return std::optional<v1::CompleteResponse>();
  if (rc != SQLITE_ROW) return SqlError(db_, "get");
  v1::CompleteResponse r;
  r.set_model(reinterpret_cast<const char*>(sqlite3_column_text(st.get(), 0)));
  const void* blob = sqlite3_column_blob(st.get(), 1);
  const int size = sqlite3_column_bytes(st.get(), 1);
  r.set_content(blob ? std::string(static_cast<const char*>(blob), size) : std::string());
  r.mutable_usage()->set_prompt_tokens(sqlite3_column_int64(st.get(), 2));
  r.mutable_usage()->set_completion_tokens(sqlite3_column_int64(st.get(), 3));
  r.mutable_usage()->set_reasoning_tokens(sqlite3_column_int64(st.get(), 4));
  r.set_cost_usd(sqlite3_column_double(st.get(), 5));
  r.set_latency_s(sqlite3_column_double(st.get(), 6));
  const unsigned char* finish = sqlite3_column_text(st.get(), 7);
  if (finish != nullptr) r.set_finish_reason(reinterpret_cast<const char*>(finish));
  const void* provider_json = sqlite3_column_blob(st.get(), 8);
  if (provider_json != nullptr) {
    r.set_provider_json(std::string(static_cast<const char*>(provider_json),
                                    sqlite3_column_bytes(st.get(), 8)));
  }
  r.set_cache_key(key);
  return std::optional<v1::CompleteResponse>(std::move(r));
}

absl::StatusOr<std::optional<v1::CompleteResponse>> ResponseCache::Get(const std::string& key) {
  {
    absl::MutexLock lock(&mu_);
    // A pending entry is the newest (a replacement of a stored one included); a miss, the
    // common case, touches no SQL at all (and never waits for the writer).
    auto it = pending_.find(key);
    if (it == pending_.end() && !stored_.contains(key)) {
      return std::optional<v1::CompleteResponse>();
    }
    if (it != pending_.end()) {
      const v1::CompleteResponse& p = it->second.response;
      v1::CompleteResponse r;  // The fields a stored entry gives back, and only those.
      r.set_model(p.model());
      r.set_content(p.content());
      r.mutable_usage()->set_prompt_tokens(p.usage().prompt_tokens());
      r.mutable_usage()->set_completion_tokens(p.usage().completion_tokens());
      r.mutable_usage()->set_reasoning_tokens(p.usage().reasoning_tokens());
      r.set_cost_usd(p.cost_usd());
      r.set_latency_s(p.latency_s());
      r.set_finish_reason(p.finish_reason());
      r.set_provider_json(p.provider_json());
      r.set_cache_key(key);
      return std::optional<v1::CompleteResponse>(std::move(r));
    }
  }
  absl::MutexLock lock(&db_mu_);
  return Lookup(key);
}

absl::Status ResponseCache::Put(const std::string& key, const CacheEntryInfo& info,
                                const v1::CompleteResponse& response, bool replace) {
  absl::MutexLock lock(&mu_);
  if (replace) {
    // The writer reads the entries of its batch without the lock: one of them is not changed
    // under it (replacements are rare, and a batch takes milliseconds).
    struct Args {
      ResponseCache* cache;
      const std::string* key;
    } args{this, &key};
    mu_.Await(absl::Condition(
        +[](Args* a) ABSL_EXCLUSIVE_LOCKS_REQUIRED(a->cache->mu_) {
          return !a->cache->writing_ || a->cache->pending_.count(*a->key) == 0;
        },
        &args));
    pending_.insert_or_assign(key, Pending{info, response, /*replace=*/true});
    return absl::OkStatus();
  }
  // The first entry under a key wins, whether it is stored or still pending.
  if (!stored_.contains(key)) pending_.try_emplace(key, Pending{info, response, false});
  return absl::OkStatus();
}

absl::Status ResponseCache::WriteBatch(
    const std::vector<std::pair<const std::string*, const Pending*>>& batch) {
  if (absl::Status s = Exec("BEGIN IMMEDIATE"); !s.ok()) return s;
  absl::Status status = absl::OkStatus();
  // One statement per kind for the whole batch, reset between entries.
  constexpr char kColumns[] =
      "INTO responses (key, profile, sweep_id, key_material, model, content, prompt_tokens, "
      "completion_tokens, reasoning_tokens, cost_usd, latency_s, finish_reason, provider_json) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)";
  Statement insert(db_, absl::StrCat("INSERT OR IGNORE ", kColumns).c_str());
  Statement replace(db_, absl::StrCat("INSERT OR REPLACE ", kColumns).c_str());
  if (!insert.ok() || !replace.ok()) status = SqlError(db_, "prepare put");
  for (const auto& [key_ptr, entry] : batch) {
    if (!status.ok()) break;
    const std::string& key = *key_ptr;
    const CacheEntryInfo& info = entry->info;
    const v1::CompleteResponse& response = entry->response;
    Statement& st = entry->replace ? replace : insert;
    sqlite3_reset(st.get());
    auto text = [&](int i, const std::string& s) {
      sqlite3_bind_text(st.get(), i, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
    };
    text(1, key);
    text(2, info.profile);
    text(3, info.sweep_id);
    text(4, info.key_material);
    text(5, response.model());
    sqlite3_bind_blob(st.get(), 6, response.content().data(),
                      static_cast<int>(response.content().size()), SQLITE_TRANSIENT);
    sqlite3_bind_int64(st.get(), 7, response.usage().prompt_tokens());
    sqlite3_bind_int64(st.get(), 8, response.usage().completion_tokens());
    sqlite3_bind_int64(st.get(), 9, response.usage().reasoning_tokens());
    sqlite3_bind_double(st.get(), 10, response.cost_usd());
    sqlite3_bind_double(st.get(), 11, response.latency_s());
    text(12, response.finish_reason());
    sqlite3_bind_blob(st.get(), 13, response.provider_json().data(),
                      static_cast<int>(response.provider_json().size()), SQLITE_TRANSIENT);
    if (sqlite3_step(st.get()) != SQLITE_DONE) {
      status = SqlError(db_, "put");
      break;
    }
  }
  if (status.ok()) status = Exec("COMMIT");
  if (!status.ok()) Exec("ROLLBACK").IgnoreError();
  return status;
}

absl::StatusOr<int64_t> ResponseCache::Export(const std::string& path,
                                              const std::string& sweep_id) {
  if (path.empty()) return absl::InvalidArgumentError("cache export: empty path");
  if (FileExists(path)) {
    return absl::AlreadyExistsError(
        absl::StrCat("cache export: '", path, "' exists; refusing to overwrite it"));
  }
  {
    // Create the target with the same schema, in rollback-journal mode so the export is one
    // self-contained file.
    absl::StatusOr<sqlite3*> out = OpenDb(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    if (!out.ok()) return out.status();
    absl::Status s = ExecOn(*out, absl::StrCat(kSchema, "PRAGMA user_version=", kSchemaVersion));
    sqlite3_close(*out);
    if (!s.ok()) return s;
  }
  Flush();
  absl::MutexLock lock(&db_mu_);
  {
    Statement attach(db_, "ATTACH DATABASE ? AS export_target");
    sqlite3_bind_text(attach.get(), 1, path.c_str(), -1, SQLITE_TRANSIENT);
    if (!attach.ok() || sqlite3_step(attach.get()) != SQLITE_DONE) {
      return SqlError(db_, "attach export target");
    }
  }
  absl::Cleanup detach = [this]() ABSL_NO_THREAD_SAFETY_ANALYSIS {
    ExecOn(db_, "DETACH DATABASE export_target").IgnoreError();
  };
  Statement copy(db_, sweep_id.empty()
                          ? "INSERT INTO export_target.responses SELECT * FROM main.responses"
                          : "INSERT INTO export_target.responses SELECT * FROM main.responses "
                            "WHERE sweep_id = ?");
  if (!copy.ok()) return SqlError(db_, "prepare export");
  if (!sweep_id.empty()) sqlite3_bind_text(copy.get(), 1, sweep_id.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(copy.get()) != SQLITE_DONE) return SqlError(db_, "export");
  return static_cast<int64_t>(sqlite3_changes(db_));
}

absl::StatusOr<CacheImportResult> ResponseCache::Import(const std::string& path) {
  if (!FileExists(path)) {
    return absl::NotFoundError(absl::StrCat("cache import: '", path, "' does not exist"));
  }
  Flush();
  absl::MutexLock lock(&db_mu_);
  {
    Statement attach(db_, "ATTACH DATABASE ? AS import_source");
    sqlite3_bind_text(attach.get(), 1, path.c_str(), -1, SQLITE_TRANSIENT);
    if (!attach.ok() || sqlite3_step(attach.get()) != SQLITE_DONE) {
      return absl::InvalidArgumentError(absl::StrCat("cache import: '", path,
                                                     "' is not a cache file: ", sqlite3_errmsg(db_)));
    }
  }
  absl::Cleanup detach = [this]() ABSL_NO_THREAD_SAFETY_ANALYSIS {
    ExecOn(db_, "DETACH DATABASE import_source").IgnoreError();
  };
  int64_t total = 0;
  int source_version = 0;
  {
    Statement version(db_, "PRAGMA import_source.user_version");
    if (version.ok() && sqlite3_step(version.get()) == SQLITE_ROW) {
      source_version = sqlite3_column_int(version.get(), 0);
    }
    if (source_version < 1 || source_version > kSchemaVersion) {
      return absl::InvalidArgumentError(absl::StrCat(
          "cache import: '", path, "' is not a uavfarm cache file of schema version 1 to ",
          kSchemaVersion));
    }
    Statement count(db_, "SELECT COUNT(*) FROM import_source.responses");
    if (!count.ok() || sqlite3_step(count.get()) != SQLITE_ROW) {
      return absl::InvalidArgumentError(
          absl::StrCat("cache import: '", path, "' has no responses table: ", sqlite3_errmsg(db_)));
    }
    total = sqlite3_column_int64(count.get(), 0);
  }
  // Named columns: an older file lacks the newer ones, and its entries get the default "".
  const std::string columns = ColumnsOfVersion(source_version);
  if (absl::Status s = ExecOn(db_, absl::StrCat("INSERT OR IGNORE INTO main.responses (", columns,
                                                ") SELECT ", columns,
                                                " FROM import_source.responses"));
      !s.ok()) {
    return s;
  }
  CacheImportResult result;
  result.imported = sqlite3_changes(db_);
  result.skipped = total - result.imported;
  if (absl::Status s = LoadStoredKeys(); !s.ok()) return s;
  return result;
}

absl::StatusOr<int64_t> ResponseCache::Size() {
  Flush();
  absl::MutexLock lock(&db_mu_);
  Statement st(db_, "SELECT COUNT(*) FROM responses");
  if (!st.ok() || sqlite3_step(st.get()) != SQLITE_ROW) return SqlError(db_, "count");
  return static_cast<int64_t>(sqlite3_column_int64(st.get(), 0));
}

}  // namespace uavfarm::gateway
