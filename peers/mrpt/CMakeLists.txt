# ces_mrpt_mcl: MRPT's CMonteCarloLocalization2D with the plan, map and scoring of ces-mcl
# (mrpt_mcl.cpp). MRPT's headers come from imported targets, so they are SYSTEM headers: their
# own warnings stay out of the build's.
find_package(CLI11 2 REQUIRED CONFIG)
add_executable(ces_mrpt_mcl mrpt_mcl.cpp)
target_link_libraries(ces_mrpt_mcl PRIVATE ces::localization mrpt::slam CLI11::CLI11)
target_compile_options(ces_mrpt_mcl PRIVATE -Wall -Wextra)
