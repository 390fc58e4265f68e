#include "coordinator/dry_run.h"

#include <sqlite3.h>
#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <set>

#include "absl/cleanup/cleanup.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "coordinator/embedded.h"
#include "coordinator/journal.h"
#include "coordinator/spec.h"

namespace uavfarm::coordinator {
namespace {

namespace fs = std::filesystem;

constexpr char kGenerator[] = "generator";
constexpr char kEvaluator[] = "evaluator";
constexpr char kSelfEvaluator[] = "self_evaluator";

// The role in an episode runner's sample key, "seed=S/rep=R/it=I/ROLE[/TAG]"; "" otherwise.
std::string RoleOfSampleKey(const std::string& key) {
  std::vector<std::string> parts = absl::StrSplit(key, '/');
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    if (parts[i].rfind("it=", 0) == 0) return parts[i + 1];
  }
  return "";
}

// The sample key inside a cache entry's key material (canonical JSON whose keys are sorted,
// so "sample_key" is the last one; sample keys hold no quotes or escapes).
std::string SampleKeyOf(const std::string& material) {
  const std::string tag = "\"sample_key\":\"";
  const size_t at = material.rfind(tag);
  if (at == std::string::npos) return "";
  const size_t start = at + tag.size();
  const size_t end = material.find('"', start);
  return end == std::string::npos ? "" : material.substr(start, end - start);
}

// Opens a cache file read-only, creating nothing beside it. A cleanly closed WAL database has
// no -wal file and is opened immutable (no -shm either); one with a -wal file (a gateway is
// writing, or died) is opened read-only so the log's entries are seen.
absl::StatusOr<sqlite3*> OpenReadOnly(const std::string& path) {
  const bool has_wal = fs::exists(path + "-wal");
  const std::string uri = absl::StrCat("file:", path, has_wal ? "?mode=ro" : "?immutable=1");
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(uri.c_str(), &db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) !=
      SQLITE_OK) {
    absl::Status s = absl::UnavailableError(
        absl::StrCat("reply cache '", path, "': ", db ? sqlite3_errmsg(db) : "out of memory"));
    sqlite3_close(db);
    return s;
  }
  sqlite3_busy_timeout(db, 5000);
  return db;
}

std::string Text(sqlite3_stmt* st, int column) {
  const unsigned char* t = sqlite3_column_text(st, column);
  return t == nullptr ? ""
                      : std::string(reinterpret_cast<const char*>(t),
                                    static_cast<size_t>(sqlite3_column_bytes(st, column)));
}

// Per-profile, per-role counts and sums of what the synthetic run's episodes did.
struct RoleTally {
  int64_t calls = 0;
  int64_t prompt_tokens = 0;
  int64_t completion_tokens = 0;
};
using Tallies = std::map<std::pair<std::string, std::string>, RoleTally>;

void Count(Tallies* tallies, const std::string& profile, const std::string& role,
           const v1::Usage& usage) {
  RoleTally& t = (*tallies)[{profile, role}];
  ++t.calls;
  t.prompt_tokens += usage.prompt_tokens();
  t.completion_tokens += usage.completion_tokens();
}

bool Called(const std::string& model, const v1::Usage& usage) {
  return !model.empty() || usage.prompt_tokens() > 0 || usage.completion_tokens() > 0;
}

// "3h05m", "12m40s", "45s", "0.8s".
std::string Duration(double s) {
  if (s < 10) return absl::StrFormat("%.1fs", s);
  const int64_t total = static_cast<int64_t>(std::llround(s));
  if (total < 60) return absl::StrCat(total, "s");
  if (total < 3600) return absl::StrFormat("%dm%02ds", total / 60, total % 60);
  const int64_t minutes = (total + 30) / 60;
  if (minutes < 48 * 60) return absl::StrFormat("%dh%02dm", minutes / 60, minutes % 60);
  return absl::StrFormat("%.1fd", s / 86400);
}

// "950", "12.3k", "4.26M".
std::string Amount(double n) {
  if (n < 1000) return absl::StrFormat("%.0f", n);
  if (n < 1e6) return absl::StrFormat("%.1fk", n / 1e3);
  return absl::StrFormat("%.2fM", n / 1e6);
}

std::string Usd(double usd) { return absl::StrFormat("$%.2f", usd); }

std::string Number(double x) { return absl::StrFormat("%g", x); }

// Rows of text aligned in columns: the first (and with `text_last` the last) left-aligned,
// the others right-aligned.
std::string Table(const std::vector<std::vector<std::string>>& rows, bool text_last) {
  std::vector<size_t> width;
  for (const auto& row : rows) {
    width.resize(std::max(width.size(), row.size()), 0);
    for (size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  std::string out;
  for (const auto& row : rows) {
    std::string line;
    for (size_t c = 0; c < row.size(); ++c) {
      const std::string pad(width[c] - row[c].size(), ' ');
      const bool left = c == 0 || (text_last && c + 1 == row.size());
      absl::StrAppend(&line, "  ", left ? row[c] : pad, left ? pad : row[c]);
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    absl::StrAppend(&out, line, "\n");
  }
  return out;
}

}  // namespace

const CallFigures* CacheFigures::Find(const std::string& profile, const std::string& role) const {
  auto it = means.find({profile, role});
  if (it == means.end()) it = means.find({profile, ""});
  return it == means.end() ? nullptr : &it->second;
}

absl::StatusOr<CacheFigures> ReadCacheFigures(const std::string& path,
                                              const std::string& sweep_id) {
  absl::StatusOr<sqlite3*> db = OpenReadOnly(path);
  if (!db.ok()) return db.status();
  absl::Cleanup close = [&] { sqlite3_close(*db); };
  sqlite3_stmt* st = nullptr;
  // The columns of the cache's `responses` table that every schema version has.
  if (sqlite3_prepare_v2(*db,
                         "SELECT profile, sweep_id, key_material, prompt_tokens, "
                         "completion_tokens, latency_s FROM responses",
                         -1, &st, nullptr) != SQLITE_OK) {
    absl::Status s = absl::FailedPreconditionError(
        absl::StrCat("reply cache '", path, "' is not a gateway cache: ", sqlite3_errmsg(*db)));
    sqlite3_finalize(st);
    return s;
  }
  absl::Cleanup finalize = [st] { sqlite3_finalize(st); };
  CacheFigures figures;
  int rc;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
    const std::string profile = Text(st, 0);
    if (!sweep_id.empty() && Text(st, 1) == sweep_id) ++figures.from_sweep;
    const std::string role = RoleOfSampleKey(SampleKeyOf(Text(st, 2)));
    for (const std::string& r : std::set<std::string>{role, ""}) {
      CallFigures& f = figures.means[{profile, r}];
      ++f.calls;
      f.prompt_tokens += static_cast<double>(sqlite3_column_int64(st, 3));
      f.completion_tokens += static_cast<double>(sqlite3_column_int64(st, 4));
      f.latency_s += sqlite3_column_double(st, 5);
    }
  }
  if (rc != SQLITE_DONE) {
    return absl::InternalError(absl::StrCat("reply cache '", path, "': ", sqlite3_errmsg(*db)));
  }
  for (auto& [key, f] : figures.means) {
    f.prompt_tokens /= f.calls;
    f.completion_tokens /= f.calls;
    f.latency_s /= f.calls;
  }
  return figures;
}

double ProfileEstimate::bound_s() const {
  return std::max({rpm_bound_s, tpm_bound_s, concurrency_bound_s});
}

namespace {

// The gateway's profile called `name`; null when it has none.
const v1::ModelProfile* ConfiguredProfile(const v1::GatewayConfig& gateway,
                                          const std::string& name) {
  for (const v1::ModelProfile& p : gateway.profiles()) {
    if (p.name() == name) return &p;
  }
  return nullptr;
}

// The embedded run of the dry run: every profile the spec names, under its own name, answered
// by the synthetic model (a synthetic profile of the config keeps its own parameters), with
// limits out of the way.
EmbeddedOptions SyntheticRun(const v1::SweepSpec& spec, const v1::GatewayConfig& gateway,
                             const std::vector<std::string>& used) {
  std::set<std::string> named(used.begin(), used.end());
  for (const std::string& name : {spec.generator_profile(), spec.evaluator_profile()}) {
    if (!name.empty()) named.insert(name);
  }
  for (const v1::MethodSpec& m : spec.methods()) {
    for (const std::string& name : {m.generator_profile(), m.evaluator_profile()}) {
      if (!name.empty()) named.insert(name);
    }
  }
  EmbeddedOptions run;
  for (const std::string& name : named) {
    v1::ModelProfile* p = run.gateway.add_profiles();
    const v1::ModelProfile* real = ConfiguredProfile(gateway, name);
    if (real != nullptr && real->provider() == "synthetic") {
      *p = *real;
    } else {
      p->set_name(name);
      p->set_provider("synthetic");
      p->set_model("error-model");
    }
    p->set_rpm(1e9);
    p->set_tpm(1e12);
    p->set_max_concurrency(64);
    p->set_cache_mode(v1::CACHE_READ_WRITE);
  }
  return run;
}

// The planned episodes and the results of sweep `sweep_id` in the journal of `run_dir`.
absl::Status ReadSweep(const std::string& run_dir, const std::string& sweep_id,
                       std::vector<v1::EpisodeSpec>* episodes,
                       std::vector<v1::EpisodeResult>* results) {
  absl::StatusOr<std::unique_ptr<Journal>> journal = Journal::Open(run_dir + "/journal.db");
  if (!journal.ok()) return journal.status();
  absl::StatusOr<std::vector<v1::EpisodeSpec>> e = (*journal)->Episodes(sweep_id);
  if (!e.ok()) return e.status();
  absl::StatusOr<std::vector<v1::EpisodeResult>> r = (*journal)->Results(sweep_id);
  if (!r.ok()) return r.status();
  *episodes = *std::move(e);
  *results = *std::move(r);
  return absl::OkStatus();
}

// The estimate of profile `name` (`real` in the gateway config, null when it has none) from
// the calls the synthetic run tallied; an earlier run's figures replace the synthetic tokens
// where they have them.
ProfileEstimate EstimateProfile(
    const std::string& name, const v1::ModelProfile* real, const Tallies& tallies,
    const CacheFigures& earlier,
    const std::function<double(const std::string&, const std::string&)>& call_latency) {
  ProfileEstimate p;
  p.name = name;
  p.configured = real != nullptr;
  p.synthetic_provider = real != nullptr && real->provider() == "synthetic";
  p.reasoning_model = real != nullptr && real->default_params().has_reasoning_effort();
  double prompt = 0, completion = 0;
  for (const std::string role : {kGenerator, kEvaluator, kSelfEvaluator}) {
    auto t = tallies.find({name, role});
    if (t == tallies.end()) continue;
    const RoleTally& tally = t->second;
    if (role == kGenerator) p.generator_calls = tally.calls;
    if (role == kEvaluator) p.evaluator_calls = tally.calls;
    if (role == kSelfEvaluator) p.self_evaluator_calls = tally.calls;
    if (const CallFigures* f = earlier.Find(name, role); f != nullptr) {
      prompt += tally.calls * f->prompt_tokens;
      completion += tally.calls * f->completion_tokens;
    } else {
      prompt += static_cast<double>(tally.prompt_tokens);
      completion += static_cast<double>(tally.completion_tokens);
    }
    p.latency_s += tally.calls * call_latency(name, role);
  }
  if (const CallFigures* f = earlier.Find(name, ""); f != nullptr) p.cached_replies = f->calls;
  p.prompt_tokens = std::llround(prompt);
  p.completion_tokens = std::llround(completion);
  if (real != nullptr) {
    p.usd =
        (prompt * real->usd_per_mtok_input() + completion * real->usd_per_mtok_output()) / 1e6;
    p.rpm = real->rpm();
    p.tpm = real->tpm();
    p.window_s = real->limit_window_s() > 0 ? real->limit_window_s() : 60;
    p.max_concurrency = real->max_concurrency() > 0 ? real->max_concurrency() : 16;
    if (p.rpm > 0) p.rpm_bound_s = p.calls() / p.rpm * p.window_s;
    if (p.tpm > 0) p.tpm_bound_s = p.tokens() / p.tpm * p.window_s;
    p.concurrency_bound_s = p.latency_s / p.max_concurrency;
  }
  return p;
}

// The wall time of the sweep: the largest of the computing time, the longest episode and each
// profile's rate and concurrency bounds, and which of them it is.
void BindWallTime(SweepEstimate* estimate) {
  estimate->wall_s = estimate->compute_s;
  estimate->wall_binding = "computing (the synthetic run's own time on this machine)";
  auto consider = [estimate](double s, std::string why) {
    if (s > estimate->wall_s) {
      estimate->wall_s = s;
      estimate->wall_binding = std::move(why);
    }
  };
  consider(estimate->longest_episode_s, "the longest episode's calls, one after another");
  for (const ProfileEstimate& p : estimate->profiles) {
    consider(p.rpm_bound_s, absl::StrCat(p.name, "'s rpm limit"));
    consider(p.tpm_bound_s, absl::StrCat(p.name, "'s tpm limit"));
    consider(p.concurrency_bound_s,
             absl::StrCat(p.name, "'s call latencies at max_concurrency ", p.max_concurrency));
  }
}

}  // namespace

absl::StatusOr<SweepEstimate> EstimateSweep(const v1::SweepSpec& spec,
                                            const v1::GatewayConfig& gateway,
                                            const EstimateOptions& options) {
  // The checks the real run makes, against the real profiles.
  absl::StatusOr<LoadedSweep> loaded = LoadSweep(spec, LocalSpecContext(gateway));
  if (!loaded.ok()) return loaded.status();
  const std::vector<std::string> used = ProfilesUsed(*loaded);
  auto configured = [&gateway](const std::string& name) {
    return ConfiguredProfile(gateway, name);
  };

  EmbeddedOptions run = SyntheticRun(spec, gateway, used);
  run.preflight = false;
  run.progress = nullptr;
  run.workers = options.workers;
  run.max_episodes = options.max_episodes;

  std::error_code ec;
  const fs::path parent =
      options.scratch_dir.empty() ? fs::temp_directory_path(ec) : fs::path(options.scratch_dir);
  fs::create_directories(parent, ec);
  std::string scratch = (parent / "uavfarm-dry-run-XXXXXX").string();
  if (mkdtemp(scratch.data()) == nullptr) {
    return absl::UnavailableError(
        absl::StrCat("cannot create a scratch directory in ", parent.string()));
  }
  absl::Cleanup remove_scratch = [&scratch] {
    std::error_code ignored;
    fs::remove_all(scratch, ignored);
  };
  run.run_root = scratch;

  const absl::Time start = absl::Now();
  absl::StatusOr<EmbeddedResult> result = RunEmbedded(spec, run);
  if (!result.ok()) return result.status();
  SweepEstimate estimate;
  estimate.compute_s = absl::ToDoubleSeconds(absl::Now() - start);
  estimate.sweep_id = result->sweep_id;
  estimate.prices_known = !gateway.profiles().empty();
  estimate.budget_usd =
      spec.budget_usd() > 0 ? spec.budget_usd() : gateway.default_sweep_budget_usd();

  std::vector<v1::EpisodeSpec> episodes;
  std::vector<v1::EpisodeResult> results;
  if (absl::Status read = ReadSweep(result->run_dir, result->sweep_id, &episodes, &results);
      !read.ok()) {
    return read;
  }
  absl::StatusOr<CacheFigures> synthetic = ReadCacheFigures(result->run_dir + "/llm-cache.sqlite");
  if (!synthetic.ok()) return synthetic.status();
  CacheFigures earlier;
  if (!options.earlier_cache_path.empty() && fs::exists(options.earlier_cache_path)) {
    absl::StatusOr<CacheFigures> read =
        ReadCacheFigures(options.earlier_cache_path, result->sweep_id);
    if (!read.ok()) return read.status();
    earlier = *std::move(read);
    estimate.cached_from_this_sweep = earlier.from_sweep;
  }
  estimate.episodes = static_cast<int64_t>(episodes.size());

  // Latency of one call of (profile, role) as it would take wall time.
  auto waits = [&](const std::string& profile) {
    const v1::ModelProfile* real = configured(profile);
    return real == nullptr || real->provider() != "synthetic";
  };
  auto call_latency = [&](const std::string& profile, const std::string& role) {
    if (!waits(profile)) return 0.0;
    const CallFigures* f = earlier.Find(profile, role);
    if (f == nullptr) f = synthetic->Find(profile, role);
    return f == nullptr ? 0.0 : f->latency_s;
  };

  std::map<std::string, const v1::EpisodeSpec*> by_id;
  for (const v1::EpisodeSpec& e : episodes) by_id[e.episode_id()] = &e;
  Tallies tallies;
  for (const v1::EpisodeResult& res : results) {
    auto it = by_id.find(res.episode_id());
    if (it == by_id.end()) continue;
    if (res.status() != v1::EPISODE_DONE) {
      ++estimate.failed_episodes;
      continue;
    }
    const v1::MethodSpec& method = it->second->method();
    const std::string& generator = method.generator_profile();
    std::string evaluator, evaluator_role;
    if (method.evaluator() == v1::EVALUATOR_SEPARATE) {
      evaluator = method.evaluator_profile();
      evaluator_role = kEvaluator;
    } else if (method.evaluator() == v1::EVALUATOR_SELF) {
      evaluator = generator;  // Self-Refine judges in the generator's conversation.
      evaluator_role = kSelfEvaluator;
    }
    const bool measured =
        earlier.Find(generator, kGenerator) != nullptr ||
        (!evaluator.empty() && earlier.Find(evaluator, evaluator_role) != nullptr);
    const bool all_wait = waits(generator) && (evaluator.empty() || waits(evaluator));
    double episode_s = 0;
    for (const v1::IterationRecord& r : res.iterations()) {
      double calls_s = 0;
      if (Called(r.generator_model(), r.generator_usage())) {
        Count(&tallies, generator, kGenerator, r.generator_usage());
        calls_s += call_latency(generator, kGenerator);
      }
      if (!evaluator.empty() && Called(r.evaluator_model(), r.evaluator_usage())) {
        Count(&tallies, evaluator, evaluator_role, r.evaluator_usage());
        calls_s += call_latency(evaluator, evaluator_role);
      }
      // The synthetic run's own latencies, unless other figures replace them.
      episode_s += (!measured && all_wait) ? r.latency_s() : calls_s;
    }
    estimate.longest_episode_s = std::max(estimate.longest_episode_s, episode_s);
  }

  std::set<std::string> names(used.begin(), used.end());
  for (const auto& [key, tally] : tallies) names.insert(key.first);
  for (const std::string& name : names) {
    ProfileEstimate p = EstimateProfile(name, configured(name), tallies, earlier, call_latency);
    estimate.calls += p.calls();
    estimate.tokens += p.tokens();
    estimate.usd += p.usd;
    estimate.sequential_s += p.latency_s;
    estimate.profiles.push_back(std::move(p));
  }

  BindWallTime(&estimate);
  return estimate;
}

absl::StatusOr<SweepEstimate> EstimateEmbeddedRun(const v1::SweepSpec& input,
                                                  const EmbeddedOptions& run) {
  EstimateOptions options;
  options.workers = run.workers;
  options.max_episodes = run.max_episodes;
  options.earlier_cache_path =
      run.gateway.cache_path().empty()
          ? absl::StrCat(run.run_root, "/", input.name(), "/llm-cache.sqlite")
          : run.gateway.cache_path();
  const v1::SweepSpec spec = PrepareSpec(input, run);
  v1::GatewayConfig gateway = run.gateway;
  if (gateway.profiles().empty()) {  // PrepareSpec put every role on this profile.
    v1::ModelProfile* p = gateway.add_profiles();
    p->set_name(spec.generator_profile());
    p->set_provider("synthetic");
  }
  return EstimateSweep(spec, gateway, options);
}

std::string FormatEstimate(const SweepEstimate& e) {
  std::string out =
      "DRY RUN: nothing was called. Every figure below is an estimate from a run of the spec on "
      "the synthetic LLM (an error model, docs/synthetic-llm.md): a plan, not evidence.\n";
  absl::StrAppend(&out, "sweep ", e.sweep_id, ": ", e.episodes, " episodes, ", e.calls,
                  " LLM calls, ", Amount(static_cast<double>(e.tokens)), " tokens");
  if (e.prices_known) absl::StrAppend(&out, ", ", Usd(e.usd));
  absl::StrAppend(&out, "\n\n");

  std::vector<std::vector<std::string>> rows = {{"profile", "calls", "generator", "evaluator",
                                                 "self-eval", "prompt tok", "completion tok", "USD",
                                                 "figures from"}};
  for (const ProfileEstimate& p : e.profiles) {
    rows.push_back(
        {p.name, absl::StrCat(p.calls()), absl::StrCat(p.generator_calls),
         absl::StrCat(p.evaluator_calls), absl::StrCat(p.self_evaluator_calls),
         Amount(static_cast<double>(p.prompt_tokens)),
         Amount(static_cast<double>(p.completion_tokens)), p.configured ? Usd(p.usd) : "-",
         p.cached_replies > 0 ? absl::StrCat(p.cached_replies, " cached replies of an earlier run")
                              : "the synthetic model"});
  }
  absl::StrAppend(&out, Table(rows, /*text_last=*/true));

  if (e.prices_known) {
    absl::StrAppend(&out, "\nwall time at the profiles' limits:\n");
    std::vector<std::vector<std::string>> limits = {
        {"profile", "calls/rpm", "tokens/tpm", "latency/concurrency"}};
    for (const ProfileEstimate& p : e.profiles) {
      if (!p.configured) continue;
      auto bound = [](double limit, double s, const std::string& what) {
        return limit > 0 ? absl::StrCat(Duration(s), " (", what, ")") : std::string("-");
      };
      limits.push_back(
          {p.name,
           bound(p.rpm, p.rpm_bound_s, absl::StrCat(Number(p.rpm), "/", Number(p.window_s), "s")),
           bound(p.tpm, p.tpm_bound_s, absl::StrCat(Number(p.tpm), "/", Number(p.window_s), "s")),
           p.synthetic_provider ? std::string("- (synthetic)")
                                : absl::StrCat(Duration(p.concurrency_bound_s), " (",
                                               p.max_concurrency, " in flight)")});
    }
    absl::StrAppend(&out, Table(limits, /*text_last=*/false));
  }
  absl::StrAppend(
      &out, "longest episode (its calls one after another): ", Duration(e.longest_episode_s), "\n");
  absl::StrAppend(&out, "computing (the synthetic run on this machine): ", Duration(e.compute_s),
                  "\n");
  if (e.prices_known) {
    absl::StrAppend(&out, "expected wall time: about ", Duration(e.wall_s), ", set by ",
                    e.wall_binding, "\n");
  } else {
    absl::StrAppend(&out, "expected wall time: at least ", Duration(e.wall_s),
                    "; the profiles' limits are unknown\n");
  }
  absl::StrAppend(&out, "the published code's sequential loop (one call at a time): ",
                  Duration(e.sequential_s), "\n");

  std::vector<std::string> notes;
  if (!e.prices_known) {
    notes.push_back(
        "prices and limits need the gateway's config: pass --gateway_config FILE for USD and "
        "wall time at the limits");
  }
  for (const ProfileEstimate& p : e.profiles) {
    if (p.reasoning_model && p.cached_replies == 0) {
      notes.push_back(absl::StrCat(
          p.name,
          " sets reasoning_effort: it bills hidden reasoning tokens as output, and the "
          "synthetic model writes none, so its completion tokens and USD are a lower bound (an "
          "earlier run's reply cache gives measured figures)"));
    }
    if (p.synthetic_provider) {
      notes.push_back(absl::StrCat(p.name,
                                   " is a synthetic profile: its replies take no wall "
                                   "time, so its latencies are not counted"));
    }
  }
  if (e.budget_usd > 0 && e.prices_known) {
    if (e.usd > e.budget_usd) {
      notes.push_back(absl::StrFormat(
          "budget %s is below the estimate %s: the gateway would stop the sweep's calls around "
          "%.0f%% of them (it reserves each call's price estimate before the call, so somewhat "
          "earlier)",
          Usd(e.budget_usd), Usd(e.usd), 100 * e.budget_usd / e.usd));
    } else {
      notes.push_back(
          absl::StrCat("budget ", Usd(e.budget_usd), " covers the estimate ", Usd(e.usd)));
    }
  }
  if (e.cached_from_this_sweep > 0) {
    notes.push_back(absl::StrCat(e.cached_from_this_sweep,
                                 " replies in the cache were recorded by this very sweep and "
                                 "would be replayed free, so the figures are an upper bound"));
  }
  if (e.failed_episodes > 0) {
    notes.push_back(absl::StrCat(e.failed_episodes,
                                 " episodes failed in the synthetic run; their calls are not "
                                 "counted"));
  }
  if (!notes.empty()) {
    absl::StrAppend(&out, "\n");
    for (const std::string& n : notes) absl::StrAppend(&out, "- ", n, "\n");
  }
  return out;
}

}  // namespace uavfarm::coordinator
