// Write and read speed of the H5MD trajectory schema for an engine-sized frame: 5000 particles
// (position, velocity, angular velocity) and 15000 contacts with every optional column.
// Run: build/tests/benchmarks/bench_h5md_write  (numbers in docs/trajectory-format.md)
#include "coarse/io/h5md_reader.hpp"
#include "coarse/io/h5md_writer.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>
#include <unistd.h>

namespace {

using namespace mm::coarse;

Snapshot engine_frame(std::size_t n, std::size_t m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto v3 = [&] { return Vec3(u(rng), u(rng), u(rng)); };
  Snapshot s;
  s.box.hi = Vec3(30, 30, 30);
  for (std::size_t i = 0; i < n; ++i) {
    s.particles.id.push_back(std::int64_t(i));
    s.particles.position.push_back(v3());
    s.particles.velocity.push_back(v3());
    s.particles.angular_velocity.push_back(v3());
    s.particles.radius.push_back(0.5);
    s.particles.mass.push_back(1.0);
  }
  Contacts c;
  for (std::size_t k = 0; k < m; ++k) {
    c.id_i.push_back(std::int64_t(k % n));
    c.id_j.push_back(std::int64_t((k * 7 + 1) % n));
    c.force.push_back(v3());
    c.force_normal.push_back(v3());
    c.force_tangential.push_back(v3());
    c.branch.push_back(v3());
    c.contact_point.push_back(v3());
    c.overlap.push_back(u(rng));
    c.delta_max.push_back(u(rng));
  }
  s.contacts = std::move(c);
  return s;
}

std::size_t frame_bytes(const Snapshot& s) {
  const std::size_t n = s.particles.size(), m = s.contacts->size();
  return n * 3 * 24 + m * (8 + 8 + 5 * 24 + 2 * 8);
}

std::string scratch(const char* name) {
  return (std::filesystem::temp_directory_path() /
          (std::string("mm_bench_") + name + "_" + std::to_string(::getpid()) + ".h5"))
      .string();
}

// state.range(0): flush after every frame (1) or not (0); range(1): gzip level.
void BM_H5mdAppendFrame(benchmark::State& state) {
  const Snapshot frame = engine_frame(5000, 15000, 1);
  const std::string file = scratch("write");
  H5mdWriterOptions opt;
  opt.overwrite = true;
  opt.gzip_level = int(state.range(1));
  {
    H5mdWriter w(file, opt);
    for (auto _ : state) {
      w.append(frame);
      if (state.range(0)) w.flush();
    }
  }
  state.SetBytesProcessed(std::int64_t(state.iterations() * frame_bytes(frame)));
  state.counters["file_MB"] = double(std::filesystem::file_size(file)) / 1e6;
  std::filesystem::remove(file);
}
BENCHMARK(BM_H5mdAppendFrame)->Args({0, 0})->Args({1, 0})->Args({0, 1})->Iterations(40)
    ->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_H5mdReadFrame(benchmark::State& state) {
  const Snapshot frame = engine_frame(5000, 15000, 2);
  const std::string file = scratch("read");
  {
    H5mdWriterOptions opt;
    opt.overwrite = true;
    H5mdWriter w(file, opt);
    for (int f = 0; f < 20; ++f) w.append(frame);
  }
  H5mdReader r(file);
  std::size_t f = 0;
  for (auto _ : state) benchmark::DoNotOptimize(r.read_frame(f++ % r.frame_count()));
  state.SetBytesProcessed(std::int64_t(state.iterations() * frame_bytes(frame)));
  std::filesystem::remove(file);
}
BENCHMARK(BM_H5mdReadFrame)->Iterations(40)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
