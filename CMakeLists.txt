cmake_minimum_required(VERSION 3.22)
project(micromacro VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 probes with a C compile

# micromacro: DEM engine (sim/), coarse-graining (coarse/), macroscopic analysis (analysis/).
# Every dependency is a Debian package; a missing one stops configuration with the package name.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MM_BUILD_BENCHMARKS "Build Google Benchmark programs" ON)
option(MM_NATIVE "Optimise for this machine's CPU (-march=native)" OFF)
# Sanitizers for every target, e.g. -DMM_SANITIZE=address,undefined (.ci/sanitize.sh,
# docs/reliability.md): every report stops the program (no recovery).
set(MM_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list for all targets (empty: none)")
if(MM_SANITIZE)
  add_compile_options(-fsanitize=${MM_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${MM_SANITIZE})
endif()

# Stop with the Debian package to install when a dependency is missing.
macro(mm_require_package name debian_package)
  find_package(${name} ${ARGN} QUIET)
  if(NOT ${name}_FOUND)
    message(FATAL_ERROR "micromacro needs ${name}: install it with `apt-get install ${debian_package}`")
  endif()
endmacro()

mm_require_package(Eigen3 libeigen3-dev NO_MODULE)
# HDF5 is linked statically: Debian's shared libhdf5 needs libcurl (for its S3 driver, which we
# never use), and curl brings 30 more libraries (TLS, Kerberos, LDAP, ...) whose loading and
# relocation cost every run of the program about 20 ms of CPU before main, a third of voro++'s
# whole run on 5000 spheres (docs/voronoi.md). The static archive is part of libhdf5-dev; with
# --as-needed the unused libcurl and libcrypto it lists are not loaded at all.
option(MM_STATIC_HDF5 "Link HDF5 statically (start-up cost, see CMakeLists.txt)" ON)
set(HDF5_USE_STATIC_LIBRARIES ${MM_STATIC_HDF5})
# FindHDF5 caches the library it found: forget a shared one from an older configuration.
if(MM_STATIC_HDF5 AND HDF5_C_LIBRARY_hdf5 MATCHES "\\.so")
  unset(HDF5_C_LIBRARY_hdf5 CACHE)
endif()
mm_require_package(HDF5 libhdf5-dev COMPONENTS C)
add_link_options(LINKER:--as-needed)
mm_require_package(CLI11 libcli11-dev CONFIG)
mm_require_package(toml11 libtoml11-dev CONFIG)
mm_require_package(fmt libfmt-dev CONFIG)
mm_require_package(OpenMP "libgomp1 (part of gcc)")
mm_require_package(PkgConfig pkg-config)
pkg_check_modules(FFTW3 QUIET IMPORTED_TARGET fftw3)
if(NOT FFTW3_FOUND)
  message(FATAL_ERROR "micromacro needs FFTW3: install it with `apt-get install libfftw3-dev`")
endif()
# CGAL is header-heavy: only the Voronoi part of coarse/ links it.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
mm_require_package(CGAL libcgal-dev)

# Warnings apply to our targets only (not to third-party headers, which are included as SYSTEM).
add_library(mm_warnings INTERFACE)
target_compile_options(mm_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local)
# GCC 12 reports a false -Wrestrict inside libstdc++ string code (GCC bug 105651).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(mm_warnings INTERFACE -Wno-restrict)
endif()
add_library(mm_optimise INTERFACE)
# sqrt without errno lets the contact law vectorise; no FMA contraction keeps the force loop's
# SIMD clones (sim/engine/contact_batch.cpp) bit-identical to the scalar loop and to MM_NATIVE.
target_compile_options(mm_optimise INTERFACE -fno-math-errno -ffp-contract=off)
# Every function and loop on a 64-byte boundary: with GCC's default 16, where the force loop's
# scatter lands in the binary moved its cost by 25 % between builds that did not touch it
# (lammps-bench.toml 4-5 % apart), so a change elsewhere read as a gain or a loss of its own
# (docs/performance.md, fifteenth round). With 64 each loop starts on a boundary of its own,
# whatever moves around it, and the builds measured ran at the faster placement's speed.
target_compile_options(mm_optimise INTERFACE -falign-functions=64 -falign-loops=64)
if(MM_NATIVE)
  target_compile_options(mm_optimise INTERFACE -march=native)
endif()

# Paths the programs need at run time (the plotting scripts).
set(MM_PLOT_SCRIPT "${CMAKE_CURRENT_SOURCE_DIR}/analysis/plot/mm_plot.py")

# A part's library is every .cpp under the folders it names; with no sources yet it is header-only.
function(mm_add_part_library target)
  cmake_parse_arguments(ARG "" "" "DIRS;PUBLIC_LINKS" ${ARGN})
  set(sources "")
  foreach(dir IN LISTS ARG_DIRS)
    file(GLOB_RECURSE found CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp")
    list(APPEND sources ${found})
  endforeach()
  if(sources)
    add_library(${target} STATIC ${sources})
    target_include_directories(${target} PUBLIC "${PROJECT_SOURCE_DIR}")
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_LINKS} PRIVATE mm_warnings mm_optimise)
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE "${PROJECT_SOURCE_DIR}")
    target_link_libraries(${target} INTERFACE ${ARG_PUBLIC_LINKS})
  endif()
endfunction()

add_subdirectory(coarse)
add_subdirectory(analysis)
add_subdirectory(sim)

if(MM_BUILD_TESTS)
  mm_require_package(GTest "libgtest-dev googletest" CONFIG)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MM_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG QUIET)
  if(benchmark_FOUND)
    add_subdirectory(tests/benchmarks)
  else()
    message(STATUS "Google Benchmark not found (apt-get install libbenchmark-dev): benchmarks not built")
  endif()
endif()
