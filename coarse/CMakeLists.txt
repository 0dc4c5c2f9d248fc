# coarse/: trajectories of any engine -> continuum fields. Knows nothing of sim/.
mm_add_part_library(mm_coarse DIRS io fields trajectory
  PUBLIC_LINKS Eigen3::Eigen HDF5::HDF5 fmt::fmt PkgConfig::FFTW3 OpenMP::OpenMP_CXX)
# CGAL power cells are kept apart: its headers are slow to compile and only Voronoi needs them.
mm_add_part_library(mm_coarse_voronoi DIRS voronoi PUBLIC_LINKS mm_coarse CGAL::CGAL)
mm_add_part_library(mm_coarse_cli DIRS cli PUBLIC_LINKS mm_coarse mm_coarse_voronoi CLI11::CLI11)
# The dump readers (coarse/io) read gzip-compressed dumps through zlib (Debian: zlib1g-dev).
mm_require_package(ZLIB zlib1g-dev)
target_link_libraries(mm_coarse PRIVATE ZLIB::ZLIB)
