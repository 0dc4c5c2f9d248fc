# Sourced by the N scans (dense_n_scan.sh, lammps_n_scan.sh): the end of a scanned scene, steps
# of compression at the paper's strain rate that write only what the timing reads. With WARM_UP
# > 0 a first phase of that many steps, untimed (run_log.timed_phase_seconds times the last):
# every N is then timed over the same steps of the protocol, after the same start. A restart
# without contact history relaxes for thousands of steps: on the 1000-particle unit of
# lammps_n_scan.sh steps 0-300 rebuild the list every 18 steps, steps 3000-30000 every 490.
# Usage: scan_scene_tail WARM_UP STEPS [MORE_OUTPUT_LINES]
scan_scene_tail() {
  if [ "$1" -gt 0 ]; then scan_compress_phase "$1"; echo; fi
  scan_compress_phase "$2"
  cat <<TOML

[output]
observables_every = $(($1 + $2))
snapshots_every = 0
contacts = false
checkpoint_every = 0
${3:-}
TOML
}

# STEPS steps of compression at the paper's strain rate.
scan_compress_phase() {
  cat <<TOML
[[protocol]]
kind = "compress"
box_strain_rate = -3.8e-5
steps = $1
TOML
}
