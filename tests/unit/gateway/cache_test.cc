#include "llm_gateway/cache.h"

#include <sqlite3.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "gtest/gtest.h"
#include "llm_gateway/cache_key.h"

namespace uavfarm::gateway {
namespace {

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/gw_" + std::to_string(::getpid()) + "_" + name;
}

v1::ModelProfile Profile() {
  v1::ModelProfile p;
  p.set_name("gen");
  p.set_provider("openai");
  p.set_base_url("http://127.0.0.1:1/v1");
  p.set_model("m1");
  p.mutable_default_params()->set_temperature(0.7);
  return p;
}

v1::CompleteRequest Request(const std::string& sample_key) {
  v1::CompleteRequest r;
  r.set_profile("gen");
  auto* m = r.add_messages();
  m->set_role("user");
  m->set_content("fly a square");
  r.set_sample_key(sample_key);
  return r;
}

std::string Key(const v1::ModelProfile& p, const v1::CompleteRequest& r) {
  return CacheKey(p, r, EffectiveParams(r, p));
}

TEST(CacheKey, IdenticalRequestsShareAKey) {
  EXPECT_EQ(Key(Profile(), Request("rep0/it0")), Key(Profile(), Request("rep0/it0")));
  EXPECT_EQ(Key(Profile(), Request("x")).size(), 64u);
}

TEST(CacheKey, EverythingThatChangesTheAnswerChangesTheKey) {
  const std::string base = Key(Profile(), Request("rep0/it0"));
  EXPECT_NE(base, Key(Profile(), Request("rep1/it0")));  // Independent repetition.
  v1::ModelProfile p = Profile();
  p.set_model("m2");
  EXPECT_NE(base, Key(p, Request("rep0/it0")));
  p = Profile();
  p.set_base_url("http://127.0.0.1:2/v1");
  EXPECT_NE(base, Key(p, Request("rep0/it0")));
  p = Profile();
  p.mutable_default_params()->set_temperature(0.2);  // A default param is part of it too.
  EXPECT_NE(base, Key(p, Request("rep0/it0")));
  v1::CompleteRequest r = Request("rep0/it0");
  r.mutable_params()->set_max_tokens(100);
  EXPECT_NE(base, Key(Profile(), r));
  r = Request("rep0/it0");
  r.mutable_messages(0)->set_role("system");
  EXPECT_NE(base, Key(Profile(), r));
}

TEST(CacheKey, NotAffectedByRoutingFields) {
  // Profile name, sweep id and deadline route and account a call; they do not change it.
  v1::ModelProfile p = Profile();
  p.set_name("other-name");
  v1::CompleteRequest r = Request("rep0/it0");
  r.set_sweep_id("sweep-9");
  r.set_deadline_s(3);
  EXPECT_EQ(Key(Profile(), Request("rep0/it0")), Key(p, r));
}

TEST(CacheKey, ReplayProfileSharesTheRecordedIdentity) {
  v1::ModelProfile replay = Profile();
  replay.set_provider("replay");
  replay.set_recorded_provider("openai");
  EXPECT_EQ(Key(Profile(), Request("k")), Key(replay, Request("k")));
}

TEST(CacheKey, Sha256MatchesAKnownVector) {
  EXPECT_EQ(Sha256Hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

v1::CompleteResponse Response(const std::string& content) {
  v1::CompleteResponse r;
  r.set_content(content);
  r.set_model("m1-2024");
  r.mutable_usage()->set_prompt_tokens(11);
  r.mutable_usage()->set_completion_tokens(7);
  r.mutable_usage()->set_reasoning_tokens(3);
  r.set_cost_usd(0.00123);
  r.set_latency_s(1.25);
  return r;
}

TEST(ResponseCache, StoresContentByteForByteWithOriginalAccounting) {
  auto cache = *ResponseCache::Open(TempPath("bytes.sqlite"));
  const std::string content = std::string("a\0b\xce\xb1\n\"q\"\t\\", 11);
  ASSERT_TRUE(cache->Put("k1", {"gen", "s1", "{}"}, Response(content)).ok());
  auto hit = *cache->Get("k1");
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->content(), content);
  EXPECT_EQ(hit->model(), "m1-2024");
  EXPECT_EQ(hit->usage().prompt_tokens(), 11);
  EXPECT_EQ(hit->usage().completion_tokens(), 7);
  EXPECT_EQ(hit->usage().reasoning_tokens(), 3);
  EXPECT_DOUBLE_EQ(hit->cost_usd(), 0.00123);
  EXPECT_DOUBLE_EQ(hit->latency_s(), 1.25);
  EXPECT_FALSE(cache->Get("k2")->has_value());
}

TEST(ResponseCache, FirstRecordingWins) {
  auto cache = *ResponseCache::Open("");
  ASSERT_TRUE(cache->Put("k", {"gen", "s", "{}"}, Response("first")).ok());
  ASSERT_TRUE(cache->Put("k", {"gen", "s", "{}"}, Response("second")).ok());
  EXPECT_EQ((*cache->Get("k"))->content(), "first");
  EXPECT_EQ(*cache->Size(), 1);
}

TEST(ResponseCache, AnEntryReadsTheSameBeforeAndAfterTheWriterStoresIt) {
  auto cache = *ResponseCache::Open(TempPath("pending.sqlite"));
  v1::CompleteResponse full = Response("pending then stored");
  full.set_attempts(3);  // Not part of an entry: neither read may return it.
  full.set_cache_hit(false);
  ASSERT_TRUE(cache->Put("k", {"gen", "s", "{}"}, full).ok());
  const std::string before = (*cache->Get("k"))->SerializeAsString();
  cache->Flush();
  const std::string after = (*cache->Get("k"))->SerializeAsString();
  EXPECT_EQ(before, after);
  EXPECT_EQ((*cache->Get("k"))->attempts(), 0);
}

TEST(ResponseCache, AStoredEntryWinsOverALaterPendingDuplicate) {
  auto cache = *ResponseCache::Open(TempPath("dup.sqlite"));
  ASSERT_TRUE(cache->Put("k", {"gen", "s", "{}"}, Response("first")).ok());
  cache->Flush();
  ASSERT_TRUE(cache->Put("k", {"gen", "s", "{}"}, Response("second")).ok());
  EXPECT_EQ((*cache->Get("k"))->content(), "first");
  cache->Flush();
  EXPECT_EQ((*cache->Get("k"))->content(), "first");
  EXPECT_EQ(*cache->Size(), 1);
}

TEST(ResponseCache, ConcurrentPutsAreAllWrittenAndSurviveAReopen) {
  const std::string path = TempPath("concurrent.sqlite");
  constexpr int kThreads = 16, kEach = 50;
  {
    auto cache = *ResponseCache::Open(path);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
      threads.emplace_back([&, t] {
        for (int i = 0; i < kEach; ++i) {
          const std::string key = "k" + std::to_string(t) + "-" + std::to_string(i);
          ASSERT_TRUE(cache->Put(key, {"gen", "s", "{}"}, Response(key)).ok());
          auto hit = cache->Get(key);  // Visible at once, written or not.
          ASSERT_TRUE(hit.ok() && hit->has_value()) << key;
          EXPECT_EQ((*hit)->content(), key);
        }
      });
    }
    for (auto& t : threads) t.join();
  }  // Closing writes whatever is still pending.
  auto cache = *ResponseCache::Open(path);
  EXPECT_EQ(*cache->Size(), kThreads * kEach);
  EXPECT_EQ((*cache->Get("k15-49"))->content(), "k15-49");
}

TEST(ResponseCache, PersistsAcrossReopen) {
  const std::string path = TempPath("persist.sqlite");
  {
    auto cache = *ResponseCache::Open(path);
    ASSERT_TRUE(cache->Put("k", {"gen", "s", "{}"}, Response("kept")).ok());
  }
  auto cache = *ResponseCache::Open(path);
  EXPECT_EQ((*cache->Get("k"))->content(), "kept");
}

TEST(ResponseCache, ExportAndImportRoundTrip) {
  auto source = *ResponseCache::Open("");
  ASSERT_TRUE(source->Put("a", {"gen", "sweep-1", "{}"}, Response("A")).ok());
  ASSERT_TRUE(source->Put("b", {"gen", "sweep-2", "{}"}, Response("B")).ok());
  const std::string all = TempPath("export_all.sqlite");
  const std::string one = TempPath("export_one.sqlite");
  std::remove(all.c_str());
  std::remove(one.c_str());
  EXPECT_EQ(*source->Export(all), 2);
  EXPECT_EQ(*source->Export(one, "sweep-2"), 1);
  EXPECT_EQ(source->Export(all).status().code(), absl::StatusCode::kAlreadyExists);

  auto target = *ResponseCache::Open("");
  ASSERT_TRUE(target->Put("a", {"gen", "local", "{}"}, Response("local A")).ok());
  CacheImportResult r = *target->Import(all);
  EXPECT_EQ(r.imported, 1);
  EXPECT_EQ(r.skipped, 1);
  EXPECT_EQ((*target->Get("a"))->content(), "local A");  // Existing entries win.
  EXPECT_EQ((*target->Get("b"))->content(), "B");

  auto partial = *ResponseCache::Open("");
  EXPECT_EQ(partial->Import(one)->imported, 1);
  EXPECT_FALSE(partial->Get("a")->has_value());
}

TEST(ResponseCache, KeepsTheFinishReasonPendingStoredAndAcrossAReopen) {
  const std::string path = TempPath("finish.sqlite");
  std::remove(path.c_str());
  {
    auto cache = *ResponseCache::Open(path);
    v1::CompleteResponse cut = Response("def main():\n    aw.fly_to([0, 0, -");
    cut.set_finish_reason("length");
    ASSERT_TRUE(cache->Put("cut", {"gen", "s", "{}"}, cut).ok());
    ASSERT_TRUE(cache->Put("whole", {"gen", "s", "{}"}, Response("done")).ok());
    EXPECT_EQ((*cache->Get("cut"))->finish_reason(), "length");  // Still pending.
    cache->Flush();
    EXPECT_EQ((*cache->Get("cut"))->finish_reason(), "length");  // From SQLite.
    EXPECT_EQ((*cache->Get("whole"))->finish_reason(), "");
  }
  auto cache = *ResponseCache::Open(path);
  EXPECT_EQ((*cache->Get("cut"))->finish_reason(), "length");
}

// A cache file as the gateway wrote it before it kept finish reasons (schema version 1).
void WriteVersion1Cache(const std::string& path) {
  std::remove(path.c_str());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  const char* sql = R"sql(
    CREATE TABLE responses (key TEXT PRIMARY KEY, profile TEXT NOT NULL, sweep_id TEXT NOT NULL,
      key_material TEXT NOT NULL, model TEXT NOT NULL, content BLOB NOT NULL,
      prompt_tokens INTEGER NOT NULL, completion_tokens INTEGER NOT NULL,
      reasoning_tokens INTEGER NOT NULL, cost_usd REAL NOT NULL, latency_s REAL NOT NULL);
    CREATE INDEX responses_sweep ON responses(sweep_id);
    INSERT INTO responses VALUES ('old', 'gen', 'sweep-0', '{}', 'm0', 'recorded in v1', 5, 6, 0,
                                  0.5, 2.0);
    PRAGMA user_version=1;
  )sql";
  char* error = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, &error), SQLITE_OK) << (error ? error : "");
  sqlite3_free(error);
  sqlite3_close(db);
}

TEST(ResponseCache, AVersion1CacheIsUpgradedInPlaceAndItsEntriesHaveNoFinishReason) {
  const std::string path = TempPath("v1.sqlite");
  WriteVersion1Cache(path);
  {
    auto cache = *ResponseCache::Open(path);
    absl::StatusOr<std::optional<v1::CompleteResponse>> old = cache->Get("old");
    ASSERT_TRUE(old.ok() && old->has_value()) << old.status();
    EXPECT_EQ((*old)->content(), "recorded in v1");
    EXPECT_EQ((*old)->usage().completion_tokens(), 6);
    EXPECT_EQ((*old)->finish_reason(), "");
    v1::CompleteResponse cut = Response("cut");
    cut.set_finish_reason("length");
    ASSERT_TRUE(cache->Put("new", {"gen", "sweep-1", "{}"}, cut).ok());
  }
  auto cache = *ResponseCache::Open(path);
  EXPECT_EQ((*cache->Get("old"))->content(), "recorded in v1");
  EXPECT_EQ((*cache->Get("new"))->finish_reason(), "length");
  // An export of the upgraded file lines its columns up with a fresh cache's.
  const std::string exported = TempPath("v1_upgraded_export.sqlite");
  std::remove(exported.c_str());
  EXPECT_EQ(*cache->Export(exported), 2);
  auto fresh = *ResponseCache::Open("");
  EXPECT_EQ(fresh->Import(exported)->imported, 2);
  EXPECT_EQ((*fresh->Get("new"))->finish_reason(), "length");
  EXPECT_EQ((*fresh->Get("old"))->finish_reason(), "");
}

TEST(ResponseCache, ImportsAVersion1File) {
  const std::string path = TempPath("v1_import.sqlite");
  WriteVersion1Cache(path);
  auto cache = *ResponseCache::Open("");
  absl::StatusOr<CacheImportResult> r = cache->Import(path);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->imported, 1);
  EXPECT_EQ((*cache->Get("old"))->content(), "recorded in v1");
  EXPECT_DOUBLE_EQ((*cache->Get("old"))->latency_s(), 2.0);
  EXPECT_EQ((*cache->Get("old"))->finish_reason(), "");
}

TEST(ResponseCache, ImportRejectsFilesThatAreNotCaches) {
  auto cache = *ResponseCache::Open("");
  EXPECT_EQ(cache->Import(TempPath("missing.sqlite")).status().code(),
            absl::StatusCode::kNotFound);
  const std::string junk = TempPath("junk.txt");
  FILE* f = std::fopen(junk.c_str(), "w");
  std::fputs("this is not sqlite, just text long enough to have a header page", f);
  std::fclose(f);
  absl::StatusOr<CacheImportResult> r = cache->Import(junk);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find(junk), std::string::npos);
}

}  // namespace
}  // namespace uavfarm::gateway
