# analysis/: macroscopic curves, jamming fits, figures. Reads what sim/ and coarse/ write.
mm_add_part_library(mm_analysis DIRS curves jamming plot
  PUBLIC_LINKS mm_coarse Eigen3::Eigen fmt::fmt)
mm_add_part_library(mm_analysis_cli DIRS cli PUBLIC_LINKS mm_analysis CLI11::CLI11)


# The one user-facing program: each part registers its subcommands (see */cli/commands.cpp).
add_executable(micromacro app/micromacro_main.cpp)
target_link_libraries(micromacro PRIVATE mm_sim_cli mm_coarse_cli mm_analysis_cli mm_warnings)
set_target_properties(micromacro PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
target_compile_definitions(mm_analysis PRIVATE MM_PLOT_SCRIPT="${MM_PLOT_SCRIPT}")
