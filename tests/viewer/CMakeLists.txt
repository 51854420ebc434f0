# ces-view (viewer/, docs/debugging.md): its command line on bad input, and its page on a real
# mail trace and a real ces-mcl trace in Debian's headless chromium (puppeteer-core from the
# viewer's npm packages).
if(NOT TARGET ces_view)
  return()
endif()
add_test(NAME "viewer: ces-view refuses truncated, foreign and other-version traces, writes atomically"
         COMMAND ${CES_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/cli.js ${CES_VIEW_COMMAND}
                 ${CMAKE_CURRENT_BINARY_DIR}/cli)
find_program(CES_CHROMIUM chromium)
if(TARGET mail AND CES_CHROMIUM)
  add_test(NAME "viewer: a mail trace's page in headless chromium (slider, particles, a collision event)"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser.sh $<TARGET_FILE:mail> ${CES_VIEW_COMMAND}
                   ${CES_VIEW_NODE_MODULES} ${CMAKE_CURRENT_BINARY_DIR}/browser)
  set_tests_properties("viewer: a mail trace's page in headless chromium (slider, particles, a collision event)"
                       PROPERTIES TIMEOUT 120 ENVIRONMENT "CES_CHROMIUM=${CES_CHROMIUM}")
endif()
if(TARGET ces_mcl AND CES_CHROMIUM)
  add_test(NAME "viewer: a ces-mcl trace's map page in headless chromium (particles move, the carry); a cut trace refused"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser_mcl.sh $<TARGET_FILE:ces_mcl> ${CES_VIEW_COMMAND}
                   ${CES_VIEW_NODE_MODULES} ${PROJECT_SOURCE_DIR}/data/radish/short/intel-first150.log.gz
                   ${CMAKE_CURRENT_BINARY_DIR}/browser-mcl)
  set_tests_properties("viewer: a ces-mcl trace's map page in headless chromium (particles move, the carry); a cut trace refused"
                       PROPERTIES TIMEOUT 120 ENVIRONMENT "CES_CHROMIUM=${CES_CHROMIUM}")
endif()
if(NOT CES_CHROMIUM AND (TARGET mail OR TARGET ces_mcl))
  message(STATUS "ces-view: chromium not found, the browser test is not run (scripts/install-deps.sh)")
endif()
