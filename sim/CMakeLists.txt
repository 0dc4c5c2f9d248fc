# sim/: the DEM engine. It writes trajectories through coarse/'s one trajectory schema.
mm_add_part_library(mm_sim DIRS contact scene engine io
  PUBLIC_LINKS mm_coarse Eigen3::Eigen toml11::toml11 fmt::fmt OpenMP::OpenMP_CXX)
mm_add_part_library(mm_sim_cli DIRS cli PUBLIC_LINKS mm_sim mm_analysis CLI11::CLI11)
