# The paper's §2 examples written in plain C++ against the runtime (the problock through the
# engine's function, as cesc emits it).
add_executable(paper_examples paper_examples.cpp)
target_link_libraries(paper_examples PRIVATE ces::runtime)

# Examples written in CES itself, built with add_ces_executable() (needs cesc).
if(TARGET cesc AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/ces/CMakeLists.txt")
  add_subdirectory(ces)
endif()

# The paper's Table 1, the mail-delivery robot (docs/mail-robot.md).
if(TARGET cesc)
  add_ces_executable(mail mail.ces)
endif()

# Table 1's sensor nets trained on labelled scans from a guided run's trace, outside the
# program's filter (docs/mail-robot.md, "Trained on labelled scans").
if(TARGET cesc)
  find_package(nlohmann_json 3.10 REQUIRED)
  add_ces_executable(mail_supervised mail_supervised.ces)
  target_link_libraries(mail_supervised PRIVATE nlohmann_json::nlohmann_json)
endif()
