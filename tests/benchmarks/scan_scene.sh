# Sourced by the N scans (dense_n_scan.sh, lammps_n_scan.sh): the end of a scanned scene, STEPS
# steps of compression at the paper's strain rate that write only what the timing reads.
# Usage: scan_scene_tail STEPS [MORE_OUTPUT_LINES]
scan_scene_tail() {
  cat <<TOML
[[protocol]]
kind = "compress"
box_strain_rate = -3.8e-5
steps = $1

[output]
observables_every = $1
snapshots_every = 0
contacts = false
checkpoint_every = 0
${2:-}
TOML
}
