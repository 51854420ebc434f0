# The paper's §2 examples written in plain C++ against the runtime (the problock through the
# engine's function, as cesc emits it).
add_executable(paper_examples paper_examples.cpp)
target_link_libraries(paper_examples PRIVATE ces::runtime)

# Examples written in CES itself, built with add_ces_executable() (needs cesc).
if(TARGET cesc AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/ces/CMakeLists.txt")
  add_subdirectory(ces)
endif()

# The mail-delivery robot (docs/mail-robot.md): the paper's Table 1 as printed (typo fixes only),
# the project's robot built on it, and the robot's training stage for its sensor nets.
if(TARGET cesc)
  add_ces_executable(table1 table1.ces)
  add_ces_executable(mail mail.ces)
  find_package(nlohmann_json 3.10 REQUIRED)
  add_ces_executable(mail_sensors mail_sensors.ces)
  target_link_libraries(mail_sensors PRIVATE nlohmann_json::nlohmann_json)
endif()

# Monte Carlo localization on a recorded laser log (docs/localization.md): examples/mcl.ces,
# installed as the command ces-mcl.
if(TARGET cesc AND TARGET ces_localization)
  add_ces_executable(ces_mcl mcl.ces)
  target_link_libraries(ces_mcl PRIVATE ces::localization)
  set_target_properties(ces_mcl PROPERTIES OUTPUT_NAME ces-mcl)
  install(TARGETS ces_mcl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# A real robot's 24-sonar ring (data/uci-wall-following/): a net trained on the labelled readings
# picks the wall-following command (docs/learning.md, "Real sonar"; scripts/wall-following.sh).
if(TARGET cesc)
  add_ces_executable(wall_following wall_following.ces)
  target_link_libraries(wall_following PRIVATE ces::datasets)
endif()
