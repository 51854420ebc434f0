# Robot programs written only from spec §6, compiled by cesc, run in the simulator.
add_ces_executable(ces_drive_straight drive_straight.ces)
add_ces_executable(ces_spin spin.ces)

foreach(case IN ITEMS "drive_straight;some" "spin;none")
  list(GET case 0 name)
  list(GET case 1 expect)
  add_test(NAME "robot program: ${name} runs its simulated time, collisions ${expect}"
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:ces_${name}>
                   -DREPORT=${CMAKE_CURRENT_BINARY_DIR}/${name}.report.json -DSECONDS=300 -DSEED=4
                   -DCOLLISIONS=${expect} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_report.cmake)
endforeach()

# The same seed gives the same report (but for the wall-clock figures).
add_test(NAME "robot program: the same seed gives the same report"
         COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:ces_spin> -DDIR=${CMAKE_CURRENT_BINARY_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/same_report.cmake)

# A 1-D Kalman filter in plain CES stays in the Gaussian form and is the closed-form filter
# (docs/language.md, "Parametric form"); the exit status says whether it agrees.
add_ces_executable(ces_kalman kalman.ces)
add_test(NAME "program: a Kalman filter of prob<double> is the closed-form filter" COMMAND ces_kalman)
# CES_PARAMETRIC=0 turns the form off: the same program then runs on samples.
add_test(NAME "program: CES_PARAMETRIC=0 runs the Kalman filter on samples" COMMAND ces_kalman)
set_tests_properties("program: CES_PARAMETRIC=0 runs the Kalman filter on samples" PROPERTIES
                     ENVIRONMENT "CES_PARAMETRIC=0" PASS_REGULAR_EXPRESSION "every state Gaussian: no")
# A 2-D constant-velocity tracker of prob<vector<double>> (tracker.ces) is the closed-form filter;
# with CES_PARAMETRIC=0 it runs on samples (N = 1000).
add_ces_executable(ces_tracker tracker.ces)
add_test(NAME "program: a 2-D tracker of prob<vector<double>> is the closed-form filter"
         COMMAND ces_tracker)
add_test(NAME "program: CES_PARAMETRIC=0 runs the 2-D tracker on samples" COMMAND ces_tracker)
set_tests_properties("program: CES_PARAMETRIC=0 runs the 2-D tracker on samples" PROPERTIES
                     ENVIRONMENT "CES_PARAMETRIC=0;CES_SAMPLES=1000"
                     PASS_REGULAR_EXPRESSION "every state Gaussian: no")

# Mixed states (docs/language.md §3.7, "Mixed states"): a robot with a which-door and a slip
# hypothesis and a Gaussian position. The Gaussian-mixture form with K = 10 components is at least
# as accurate as the sampled filter with 100 particles over 50 seeds (the exit status; the
# tolerance is 4.5 standard errors of the paired difference). bench/doors.sh measures more.
add_ces_executable(ces_doors doors.ces)
add_test(NAME "program: a mixture of 10 Gaussians is as accurate as 100 samples (doors, 50 seeds)"
         COMMAND ces_doors --seeds 50 --components 10 --ratio 10)
# CES_PARAMETRIC=0: no mixtures, both runs on samples (the program says so and fails).
add_test(NAME "program: CES_PARAMETRIC=0 runs the doors filter on samples only"
         COMMAND ces_doors --seeds 2)
set_tests_properties("program: CES_PARAMETRIC=0 runs the doors filter on samples only" PROPERTIES
                     ENVIRONMENT "CES_PARAMETRIC=0" PASS_REGULAR_EXPRESSION "mixture form held: no")

# Training with default settings (docs/language.md, "Function approximators"): a net trained
# only through a branch in a problock, and a plain double computed from an expectation trained
# with .train().
add_ces_executable(ces_spec_learning spec_learning.ces)
add_test(NAME "learning program: spec_learning learns both tasks with default settings"
         COMMAND ces_spec_learning)
set_tests_properties("learning program: spec_learning learns both tasks with default settings"
                     PROPERTIES TIMEOUT 600) # the exit status says whether both were learned

# The paper's Table 1 (examples/table1.ces) and the project's mail robot (examples/mail.ces,
# docs/mail-robot.md) through the program lifecycle: they translate, train briefly, save, reload
# and run.
foreach(program table1 mail)
  if(TARGET ${program})
    add_test(NAME "robot program: ${program} trains, saves, reloads and runs"
             COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${program}> -DNAME=${program}
                     -DDIR=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/mail_lifecycle.cmake)
  endif()
endforeach()
if(TARGET mail)
  if(TARGET mail_sensors)
    add_test(NAME "robot program: mail_sensors trains the mail robot's sensor nets on a trace"
             COMMAND ${CMAKE_COMMAND} -DMAIL=$<TARGET_FILE:mail>
                     -DSENSORS=$<TARGET_FILE:mail_sensors> -DDIR=${CMAKE_CURRENT_BINARY_DIR}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/mail_sensors.cmake)
  endif()
  # The soak run: the paper's program for 8 simulated hours, about a minute and a half.
  add_test(NAME "robot program: 8 simulated hours, no memory growth, every figure finite"
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/soak.sh ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/soak 8)
  # COST (seconds, roughly): ctest starts the longest tests first, so that without the timings
  # of an earlier run (a clean checkout) the short ones fill the other core around them.
  set_tests_properties("robot program: 8 simulated hours, no memory growth, every figure finite"
                       PROPERTIES COST 80)
endif()
