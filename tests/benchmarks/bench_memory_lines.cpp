// What the memory of this machine gives one core, the roof for the force loop at large N
// (docs/performance.md, seventeenth round): sequential reads, and independent random cache
// lines read or read-modified-written, over an array far beyond the caches (1 GB on huge pages,
// as the engine's arrays are), without and with software prefetch. Counter `ns_per_line`. At
// N = 1e6 the step costs ~43 ns per particle-step more than at 8e3: compare it with these.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdlib>
#include <random>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace {

constexpr std::size_t kBytes = std::size_t{1} << 30;
constexpr std::size_t kDoubles = kBytes / sizeof(double);
constexpr std::size_t kLines = kBytes / 64;
constexpr std::size_t kRandomReads = std::size_t{1} << 22;
constexpr std::size_t kAhead = 32;  // prefetch distance, in lines

struct Memory {
  double* a = nullptr;
  std::vector<std::uint32_t> line;  // random line indices
  Memory() {
    a = static_cast<double*>(std::aligned_alloc(std::size_t{2} << 20, kBytes));
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(a, kBytes, MADV_HUGEPAGE);
#endif
    for (std::size_t i = 0; i < kDoubles; ++i) a[i] = 1.0;
    line.resize(kRandomReads + kAhead);
    std::mt19937 g(7);
    std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(kLines - 1));
    for (auto& v : line) v = pick(g);
  }
  ~Memory() { std::free(a); }
};

Memory& memory() {
  static Memory m;
  return m;
}

void Sequential(benchmark::State& state) {
  const double* a = memory().a;
  for (auto _ : state) {
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    for (std::size_t i = 0; i < kDoubles; i += 8) {
      s0 += a[i] + a[i + 1];
      s1 += a[i + 2] + a[i + 3];
      s2 += a[i + 4] + a[i + 5];
      s3 += a[i + 6] + a[i + 7];
    }
    benchmark::DoNotOptimize(s0 + s1 + s2 + s3);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * kBytes));
  state.counters["ns_per_line"] = benchmark::Counter(static_cast<double>(state.iterations() * kLines),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

template <bool Write, bool Prefetch>
void RandomLines(benchmark::State& state) {
  double* a = memory().a;
  const std::uint32_t* line = memory().line.data();
  for (auto _ : state) {
    double s = 0;
    for (std::size_t i = 0; i < kRandomReads; ++i) {
      if constexpr (Prefetch) __builtin_prefetch(a + std::size_t{line[i + kAhead]} * 8, Write ? 1 : 0);
      double& v = a[std::size_t{line[i]} * 8];
      if constexpr (Write) v += 1.0;
      else s += v;
    }
    benchmark::DoNotOptimize(s);
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_line"] = benchmark::Counter(static_cast<double>(state.iterations() * kRandomReads),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// Random lines within the first MB megabytes only: where the caches end for one core. The force
// loop's data per particle (~400 B: the state, the two lists and the history) puts N = 8e3 at
// ~3 MB and N = 2.7e4 at ~11 MB (docs/performance.md, eighteenth round).
void RandomLineReadsWithin(benchmark::State& state) {
  const double* a = memory().a;
  const std::uint32_t* line = memory().line.data();
  const std::size_t lines = static_cast<std::size_t>(state.range(0)) * (std::size_t{1} << 20) / 64;
  for (auto _ : state) {
    double s = 0;
    for (std::size_t i = 0; i < kRandomReads; ++i) s += a[std::size_t{line[i] % lines} * 8];
    benchmark::DoNotOptimize(s);
  }
  state.counters["ns_per_line"] = benchmark::Counter(static_cast<double>(state.iterations() * kRandomReads),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(Sequential)->Unit(benchmark::kMillisecond);
BENCHMARK(RandomLineReadsWithin)->ArgName("MB")->RangeMultiplier(2)->Range(1, 256)->Unit(benchmark::kMillisecond);
BENCHMARK(RandomLines<false, false>)->Name("RandomLineReads")->Unit(benchmark::kMillisecond);
BENCHMARK(RandomLines<false, true>)->Name("RandomLineReads/prefetched")->Unit(benchmark::kMillisecond);
BENCHMARK(RandomLines<true, false>)->Name("RandomLineUpdates")->Unit(benchmark::kMillisecond);
BENCHMARK(RandomLines<true, true>)->Name("RandomLineUpdates/prefetched")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
