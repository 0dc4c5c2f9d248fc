# Google Benchmark programs (not tests): run them by hand or through tests/benchmarks/*.sh.
file(GLOB bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(src IN LISTS bench_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mm_sim mm_coarse mm_coarse_voronoi mm_analysis benchmark::benchmark mm_warnings)
endforeach()
