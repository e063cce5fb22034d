// What one session snapshot costs to encode and to write to each store, away
// from tracking (bench/snapshot_cost.sh measures it inside a running server).
// The snapshot has the size of a replay's: a 1.7 MB request (60 background
// JPEGs) and 500 particles of 20 numbers.
//   build/bench/posestream_snapshot_bench [--benchmark_filter=...]
// The Redis cases need POSESTREAM_BENCH_REDIS=redis://HOST:PORT/DB (a
// redis-server of their own: they write keys bench:snapshot:*).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>

#include "server/directory_snapshot_store.h"
#include "server/redis_snapshot_store.h"
#include "server/session_snapshot.h"

namespace posestream::server {
namespace {

// The request apart, as the server encodes it.
const std::string& ReplaySizedRequest() {
  static const std::string* r = [] {
    std::mt19937_64 rng(1);
    auto* r = new std::string(1700000, '\0');  // JPEG bytes do not compress
    for (char& c : *r) c = static_cast<char>(rng());
    return r;
  }();
  return *r;
}

const snapshot::v1::SessionSnapshot& ReplaySizedSnapshot() {
  static const snapshot::v1::SessionSnapshot* s = [] {
    auto* s = new snapshot::v1::SessionSnapshot;
    std::mt19937_64 rng(2);
    s->set_session_id("bench-session");
    snapshot::v1::FilterState* f = s->mutable_filter();
    f->set_rows(20);
    f->set_cols(500);
    for (int i = 0; i < 20 * 500; ++i) f->add_particles(1e-3 * i);
    for (int i = 0; i < 500; ++i) f->add_weights(1.0 / 500);
    for (int i = 0; i < 4; ++i) f->add_rng_words(rng());
    return s;
  }();
  return *s;
}

void BM_EncodeSnapshot(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(EncodeSnapshotFile(ReplaySizedSnapshot(), ReplaySizedRequest()));
  state.SetBytesProcessed(state.iterations() * ReplaySizedRequest().size());
}
BENCHMARK(BM_EncodeSnapshot)->UseRealTime()->Unit(benchmark::kMillisecond);

void PutLoop(benchmark::State& state, SnapshotStore& store) {
  const std::string bytes = EncodeSnapshotFile(ReplaySizedSnapshot(), ReplaySizedRequest());
  for (auto _ : state) {
    if (absl::Status s = store.Put("bench-session", bytes); !s.ok()) {
      state.SkipWithError(std::string(s.message()).c_str());
      return;
    }
  }
  state.SetBytesProcessed(state.iterations() * bytes.size());
}

void BM_DirectoryPut(benchmark::State& state) {
  DirectorySnapshotStore::Options o;
  o.dir = (std::filesystem::temp_directory_path() / "posestream_bench_snapshots")
              .string();
  if (const char* dir = std::getenv("POSESTREAM_BENCH_SNAPSHOT_DIR")) o.dir = dir;
  auto store = DirectorySnapshotStore::Create(o);
  if (!store.ok()) {
    state.SkipWithError(std::string(store.status().message()).c_str());
    return;
  }
  PutLoop(state, **store);
  (*store)->Remove("bench-session").IgnoreError();
}
BENCHMARK(BM_DirectoryPut)->UseRealTime()->Unit(benchmark::kMillisecond);

std::unique_ptr<RedisSnapshotStore> BenchRedis(benchmark::State& state) {
  const char* url = std::getenv("POSESTREAM_BENCH_REDIS");
  if (url == nullptr) {
    state.SkipWithError("set POSESTREAM_BENCH_REDIS=redis://HOST:PORT/DB");
    return nullptr;
  }
  RedisSnapshotStore::Options o;
  o.url = url;
  o.key_prefix = "bench:snapshot:";
  auto store = RedisSnapshotStore::Create(o);
  if (!store.ok()) {
    state.SkipWithError(std::string(store.status().message()).c_str());
    return nullptr;
  }
  return std::move(*store);
}

void BM_RedisPut(benchmark::State& state) {
  if (auto store = BenchRedis(state)) PutLoop(state, *store);
}
BENCHMARK(BM_RedisPut)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_RedisGet(benchmark::State& state) {
  auto store = BenchRedis(state);
  if (!store) return;
  const std::string bytes = EncodeSnapshotFile(ReplaySizedSnapshot(), ReplaySizedRequest());
  if (!store->Put("bench-session", bytes).ok()) {
    state.SkipWithError("the Put before the Gets failed");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(store->Get("bench-session"));
  state.SetBytesProcessed(state.iterations() * bytes.size());
  store->Remove("bench-session").IgnoreError();
}
BENCHMARK(BM_RedisGet)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace posestream::server

BENCHMARK_MAIN();
