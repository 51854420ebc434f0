# The particle-filter peer's agreement test (pf_agreement.cpp): CES and Orocos BFL on the same
# scenario reach the same posterior. Built only when BFL (liborocos-bfl-dev) is installed.
find_package(OrocosBFL)
if(OrocosBFL_FOUND)
  add_executable(ces_pf_agreement pf_agreement.cpp)
  target_include_directories(ces_pf_agreement PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_link_libraries(ces_pf_agreement PRIVATE ces::runtime OrocosBFL::bfl ces_catch_main)
  target_compile_options(ces_pf_agreement PRIVATE -Wall -Wextra)
  catch_discover_tests(ces_pf_agreement TEST_PREFIX "peer: " EXTRA_ARGS -w NoTests)
else()
  message(STATUS "Orocos BFL not found (liborocos-bfl-dev): the particle-filter peer test is skipped")
endif()
