# One GoogleTest program per part; each test file lives in tests/<part>/ and is named after what
# it proves. Tests find shared fixtures through MM_TEST_DATA and the peers through MM_SHARED_DIR.
include(GoogleTest)
set(MM_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The shared/ folder (peers, reference)")

function(mm_add_test_program part)
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/*.cpp")
  if(NOT sources)
    return()
  endif()
  set(exe mm_tests_${part})
  add_executable(${exe} ${sources})
  target_link_libraries(${exe} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main mm_warnings)
  add_dependencies(${exe} micromacro)  # end-to-end tests run the program
  target_compile_definitions(${exe} PRIVATE
    MM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    MM_SHARED_DIR="${MM_SHARED_DIR}"
    MM_BINARY="${PROJECT_BINARY_DIR}/micromacro"
    MM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # ctest runs tests side by side: one OpenMP thread each (the threading test sets its own).
  gtest_discover_tests(${exe} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${part} ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
endfunction()

mm_add_test_program(sim mm_sim mm_sim_cli)
mm_add_test_program(coarse mm_coarse mm_coarse_voronoi mm_coarse_cli)
mm_add_test_program(analysis mm_analysis mm_analysis_cli)
