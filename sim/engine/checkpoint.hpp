#pragma once
// A run's checkpoint, DIR/checkpoint.mmck: the whole state a bit-identical continuation needs
// (the System with its neighbour list and every contact's history, where the protocol stands,
// where the outputs stand) and the fingerprint of the scene it belongs to. docs/checkpoints.md.
#include <cstdint>
#include <filesystem>

#include "sim/engine/system.hpp"
#include "sim/scene/scene.hpp"

namespace mm::sim {

// Where the protocol loop goes on: step `k` (1-based) of phase `phase` with that phase's plan
// (k == 1: the phase has not started and its plan is made from the state, as in a fresh run).
struct ProtocolPosition {
  std::uint64_t phase = 0;
  std::int64_t k = 1;
  std::int64_t plan_steps = 0;
  double plan_strain_rate = 0.0;
};

// How far the outputs had got, all flushed (and fsynced) before the checkpoint was written.
struct OutputPosition {
  std::uint64_t csv_bytes = 0;       // observables.csv length
  std::int64_t csv_last_step = -1;   // step of its last row
  std::uint64_t csv_rows = 0;        // rows after the header (= rows of each H5 observable)
  std::uint64_t frames = 0;          // trajectory.h5 frames
  std::int64_t last_frame_step = -1;
};

struct RunCheckpoint {
  std::uint64_t scene_fingerprint = 0;
  ProtocolPosition position;
  OutputPosition output;
  double initial_mechanical_energy = 0.0;  // E_mech of the first row, for e_dissipated
  std::int32_t threads = 1;                // OpenMP threads of the run (they fix the sum order)
};

// 64-bit fingerprint of what a run depends on: the scene file's bytes when scene.path names a
// file (else a canonical text of every Scene value), plus the bytes of the [particles] from file.
std::uint64_t scene_fingerprint(const Scene& scene);

// Writes `file` atomically (docs/checkpoints.md); returns the bytes written.
std::size_t write_checkpoint(const std::filesystem::path& file, const System& system,
                             const RunCheckpoint& run);

// Reads `file`, refusing a truncated or corrupt one, or one of another scene (fingerprint), and
// puts `system` (built from the same scene, as a fresh run builds it) exactly in the state it had
// when the checkpoint was written.
void restore_checkpoint(const std::filesystem::path& file, const Scene& scene, System& system,
                        RunCheckpoint& run);

}  // namespace mm::sim
