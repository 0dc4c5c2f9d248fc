// Bounded fuzz run in the default suite: random byte edits, truncations and line swaps of the real
// fixtures go through every dump parser (tests/fuzz/fuzz_dump_body.hpp); only ParseError may come
// out. The long libFuzzer run is documented in docs/dump-formats.md.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <random>

#include "dump_fixtures.hpp"
#include "tests/fuzz/bounded_run.hpp"
#include "tests/fuzz/fuzz_dump_body.hpp"
#include "tests/fuzz/mutator.hpp"

namespace mm::coarse {
namespace {

std::string head_of(const std::string& path, std::size_t bytes) {
  std::string text = test::slurp(path);
  if (path.size() > 3 && path.substr(path.size() - 3) == ".gz") return text.substr(0, bytes);  // compressed bytes too
  return text.substr(0, bytes);
}

TEST(DumpFuzz, MutatedRealFilesOnlyGiveParseErrors) {
  test::TempDir tmp("fuzz");
  const std::vector<std::string> seeds = {
      head_of(test::data("lammps/atoms.dump"), 3000),         head_of(test::data("lammps/contacts.dump"), 3000),
      head_of(test::data("lammps/triclinic.dump"), 2000),     head_of(test::data("lammps/frames/dump.14500.txt"), 2000),
      head_of(test::data("liggghts/atoms.dump"), 2000),       head_of(test::data("lammps/atoms.dump.gz"), 2000),
      head_of(test::data("mercurydpm/smoke.data.gz"), 1500),  "# 0 1\n# 0 0 0 10 10 10\n# 0.5 0.5 0 0 0 0\n"
                                                              "0 1 2 1 1 1 0.1 0 1 0 1 0 0 0 1 0\n0 2 1 1 1 1 0.1 0 1 0 -1 0 0 0 -1 0\n",
      "MercuryDPM 1.0 name x\nxMin 0 xMax 1 yMin 0 yMax 1 zMin 0 zMax 1\ntimeStep 0.1\nSpecies 1\n"
      "LinearViscoelasticSpecies id 0 density 2000\nBoundaries 1\nPeriodicBoundary id 0 normal 1 0 0\n"
      "Particles 1\nBaseParticle id 0 indSpecies 0 position 0 0 0\n"};
  std::mt19937_64 rng(20261213);
  const std::string alphabet = "0123456789 \n-+.eEnaifITEM:#\t\r\0x";
  std::size_t runs = 0;
  for (int round = 0; round < 60; ++round) {
    for (const std::string& seed : seeds) {
      std::string s = seed;
      const int edits = 1 + static_cast<int>(rng() % 8);
      for (int e = 0; e < edits && !s.empty(); ++e) {
        const std::size_t at = rng() % s.size();
        switch (rng() % 5) {
          case 0: s[at] = alphabet[rng() % alphabet.size()]; break;                  // replace a byte
          case 1: s.insert(at, 1, alphabet[rng() % alphabet.size()]); break;         // insert
          case 2: s.erase(at, 1 + rng() % 16); break;                                // delete a run
          case 3: s.resize(at); break;                                               // truncate
          case 4: s.insert(at, std::to_string(rng() % 2 ? rng() : rng() % 100)); break;  // big numbers
        }
      }
      EXPECT_NO_THROW(fuzz::run_dump_parsers(reinterpret_cast<const std::uint8_t*>(s.data()), s.size(), tmp.dir.string()));
      ++runs;
    }
  }
  EXPECT_EQ(runs, 60 * seeds.size());
}

// The shared mutation fuzzer (tests/fuzz/mutator.hpp: dump headers, extreme numbers, duplicated
// and swapped lines, long runs), thousands of mutants per fixture, in a child process whose
// address space is capped at 2 GiB: no crash, no unbounded allocation, only ParseError.
TEST(DumpFuzz, ThousandsOfStructuredMutantsPerFixtureInABoundedProcess) {
  test::TempDir tmp("fuzz2");
  const std::vector<std::string> seeds = {
      head_of(test::data("lammps/atoms.dump"), 1500),         head_of(test::data("lammps/contacts.dump"), 1500),
      head_of(test::data("lammps/triclinic.dump"), 1500),     head_of(test::data("lammps/granular_contacts.dump"), 1500),
      head_of(test::data("liggghts/atoms.dump"), 1500),       head_of(test::data("liggghts/label_contacts.dump"), 1500),
      head_of(test::data("lammps/atoms.dump.gz"), 1500),      test::slurp(test::data("mercurydpm/smoke.ene")).substr(0, 1500),
      head_of(test::data("mercurydpm/smoke.restart.gz"), 1500)};
#ifdef MM_UNDER_ASAN
  const int per_seed = 250;  // instrumented parsers are slow; the full count ran clean once
#else
  const int per_seed = 1000;
#endif
  const auto start = std::chrono::steady_clock::now();
  const std::string failure = mm::test::fuzz::run_bounded([&] {
    for (std::size_t k = 0; k < seeds.size(); ++k) {
      mm::test::fuzz::Mutator mutator(7000 + k, mm::test::fuzz::dump_tokens());
      for (int m = 0; m < per_seed; ++m) {
        const std::string s = mutator.mutate(seeds[k]);
        fuzz::run_dump_parsers(reinterpret_cast<const std::uint8_t*>(s.data()), s.size(), tmp.dir.string());
      }
    }
  }, std::size_t{2} << 30);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "[dump fuzz] " << seeds.size() * per_seed << " mutants in " << seconds << " s ("
            << seeds.size() * per_seed / seconds << " per second)\n";
  EXPECT_EQ(failure, "") << "the failing input was " << (tmp.dir / "input.data");
}

}  // namespace
}  // namespace mm::coarse
