# tangle tests: GoogleTest executables (test_core, test_models, test_validation) and
# command-line tests that run the built `tangle` binary through tests/run_cli_expect.cmake.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB TANGLE_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(test_core ${TANGLE_CORE_TESTS})
target_link_libraries(test_core PRIVATE tangle_protocols GTest::gtest_main)
target_compile_definitions(test_core PRIVATE TANGLE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_options(test_core PRIVATE ${TANGLE_WARNINGS})
gtest_discover_tests(test_core DISCOVERY_MODE PRE_TEST)

file(GLOB TANGLE_ANALYSIS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/analysis/*.cpp)
add_executable(test_analysis ${TANGLE_ANALYSIS_TESTS})
target_link_libraries(test_analysis PRIVATE tangle_core GTest::gtest_main)
target_compile_options(test_analysis PRIVATE ${TANGLE_WARNINGS})
gtest_discover_tests(test_analysis DISCOVERY_MODE PRE_TEST)

file(GLOB TANGLE_MODEL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/models/*.cpp)
if(TANGLE_MODEL_TESTS)
  add_executable(test_models ${TANGLE_MODEL_TESTS})
  # The cantilever tests assert the analytic benchmarks of validation/.
  target_link_libraries(test_models PRIVATE tangle_models tangle_validation GTest::gtest_main)
  target_compile_definitions(test_models PRIVATE TANGLE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_options(test_models PRIVATE ${TANGLE_WARNINGS})
  gtest_discover_tests(test_models DISCOVERY_MODE PRE_TEST)
endif()

# Analytic benchmarks of validation/ in their quick variants (label validation, seconds).
file(GLOB TANGLE_VALIDATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/validation/*.cpp)
add_executable(test_validation ${TANGLE_VALIDATION_TESTS})
target_link_libraries(test_validation PRIVATE tangle_validation GTest::gtest_main)
target_compile_options(test_validation PRIVATE ${TANGLE_WARNINGS})
gtest_discover_tests(test_validation DISCOVERY_MODE PRE_TEST PROPERTIES LABELS validation)

# --- Command-line tests: run `tangle` and check its exit code and output ---
# tangle_cli_test(NAME EXIT CODE ARGS a|b|c [STDERR text] [STDOUT text] [STDOUT_FILE path]
#                 [EXPECT_FROM scene])
# ARGS are separated by '|'; EXPECT_FROM: a scene whose `# expect:` line stderr must contain
# and whose `# args:` line (if any) is appended to ARGS.
set(TANGLE_CLI_RUNNER ${CMAKE_CURRENT_SOURCE_DIR}/run_cli_expect.cmake)
function(tangle_cli_test name)
  cmake_parse_arguments(T "" "EXIT;ARGS;STDERR;STDOUT;STDOUT_FILE;EXPECT_FROM" "" ${ARGN})
  add_test(NAME cli.${name}
    COMMAND ${CMAKE_COMMAND} -DTANGLE=$<TARGET_FILE:tangle> "-DARGS=${T_ARGS}" -DEXIT=${T_EXIT}
      "-DSTDERR=${T_STDERR}" "-DSTDOUT=${T_STDOUT}" "-DSTDOUT_FILE=${T_STDOUT_FILE}"
      "-DEXPECT_FROM=${T_EXPECT_FROM}"
      -P ${TANGLE_CLI_RUNNER}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli)
endfunction()

tangle_cli_test(version EXIT 0 ARGS "--version" STDOUT "tangle ${PROJECT_VERSION}")
# --version names each library with the version the build found (CHOLMOD's from its header).
file(STRINGS "${CHOLMOD_INCLUDE_DIR}/cholmod_core.h" cholmod_defines REGEX "#define CHOLMOD_(MAIN|SUB|SUBSUB)_VERSION ")
string(REGEX REPLACE ".*MAIN_VERSION ([0-9]+).*SUB_VERSION ([0-9]+).*SUBSUB_VERSION ([0-9]+).*" "\\1.\\2.\\3"
  cholmod_version "${cholmod_defines}")
foreach(library "Eigen ${Eigen3_VERSION}" "CHOLMOD ${cholmod_version}" "Ceres ${Ceres_VERSION}" "SUNDIALS ${SUNDIALS_VERSION}")
  string(REGEX REPLACE " .*" "" library_name "${library}")
  tangle_cli_test(version_names_${library_name} EXIT 0 ARGS "--version" STDOUT "${library}")
endforeach()
tangle_cli_test(help EXIT 0 ARGS "--help" STDOUT "check")
tangle_cli_test(check_help EXIT 0 ARGS "check|--help" STDOUT "--set")
tangle_cli_test(run_help EXIT 0 ARGS "run|--help" STDOUT "--out")
tangle_cli_test(keys_help EXIT 0 ARGS "keys|--help" STDOUT "keys")
tangle_cli_test(analyze_help EXIT 0 ARGS "analyze|--help" STDOUT "--at")
tangle_cli_test(analyze_without_folder EXIT 2 ARGS "analyze" STDERR "tangle: error: ")
tangle_cli_test(analyze_missing_folder EXIT 2 ARGS "analyze|no_such_run" STDERR "run folder no_such_run: no such folder")
tangle_cli_test(analyze_at_not_a_number EXIT 2 ARGS "analyze|.|--at|0,half" STDERR "tangle: error: ")
tangle_cli_test(no_subcommand EXIT 2 ARGS "" STDERR "tangle: error: ")
tangle_cli_test(unknown_subcommand EXIT 2 ARGS "frobnicate" STDERR "tangle: error: ")
tangle_cli_test(check_without_scene EXIT 2 ARGS "check" STDERR "tangle: error: ")
tangle_cli_test(check_missing_file EXIT 2 ARGS "check|no_such_scene.toml" STDERR "no_such_scene.toml: cannot read")
tangle_cli_test(keys EXIT 0 ARGS "keys" STDOUT_FILE "${PROJECT_SOURCE_DIR}/docs/scene-keys.md")
# Bad input on `run` is refused before any work is done.
tangle_cli_test(run_bad_set EXIT 2 ARGS "run|--set|contact.friction=-1"
  STDERR "tangle: error: --set: key 'contact.friction' = -1: must be >= 0")
tangle_cli_test(run_unknown_set_key EXIT 2 ARGS "run|--set|contact.frction=0"
  STDERR "did you mean 'contact.friction'?")
# A run whose solver fails exits with code 1 and says where: one Newton iteration per solve and
# no room to halve the increment.
tangle_cli_test(run_solver_failure EXIT 1
  ARGS "run|--clean|--out|run_solver_failure|--set|solver.kind=\"quasistatic\"|--set|contact.friction=0|--set|solver.max_iterations=1|--set|solver.increment=2e-3|--set|solver.min_increment=2e-3|--set|solver.max_increment=2e-3|--set|output.vtk=false|--set|output.plots=false"
  STDERR "tangle: run failed: quasi-static increment 1 from load 0 l failed at the smallest increment")
tangle_cli_test(check_set_applied EXIT 0
  ARGS "check|${PROJECT_SOURCE_DIR}/configs/pair_strength.toml|--set|shapes.staple.theta=60|--set|contact.law=hooke"
  STDOUT "theta = 60.0")

# Every scene in configs/ is valid and builds.
file(GLOB TANGLE_CONFIG_SCENES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/configs/*.toml ${PROJECT_SOURCE_DIR}/configs/examples/*.toml)
foreach(scene ${TANGLE_CONFIG_SCENES})
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${scene})
  string(REGEX REPLACE "[/.]" "_" tname "${rel}")
  tangle_cli_test(${tname} EXIT 0 ARGS "check|${scene}" STDOUT "is valid:")
endforeach()

# Every broken scene is refused with exit code 2 and a message naming what is wrong. The first
# line of each is `# expect: TEXT` (a substring of the message); an optional second line
# `# args: A|B` adds command-line arguments. The runner reads both from the scene itself.
file(GLOB TANGLE_BROKEN_SCENES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenes/broken/*.toml)
foreach(scene ${TANGLE_BROKEN_SCENES})
  get_filename_component(stem ${scene} NAME_WE)
  tangle_cli_test(broken_${stem} EXIT 2 ARGS "check|${scene}" EXPECT_FROM ${scene})
endforeach()

# End-to-end runs of the protocols (protocols/).
file(GLOB TANGLE_APP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_executable(test_app ${TANGLE_APP_TESTS})
target_link_libraries(test_app PRIVATE tangle_cli GTest::gtest_main)
# The end-to-end tests of stopping and resuming run the tangle binary as a child process.
target_compile_definitions(test_app PRIVATE TANGLE_EXECUTABLE="$<TARGET_FILE:tangle>")
add_dependencies(test_app tangle)
target_compile_options(test_app PRIVATE ${TANGLE_WARNINGS})
gtest_discover_tests(test_app DISCOVERY_MODE PRE_TEST TEST_FILTER "-Validation*:Long*:Analyze*:LammpsRun*")
# `tangle analyze` on one small bundle run, which AnalyzeSetup makes first.
gtest_discover_tests(test_app DISCOVERY_MODE PRE_TEST TEST_FILTER "AnalyzeSetup.*" PROPERTIES FIXTURES_SETUP analyze_run)
gtest_discover_tests(test_app DISCOVERY_MODE PRE_TEST TEST_FILTER "Analyze.*" PROPERTIES FIXTURES_REQUIRED analyze_run)
# Quick validation studies (label validation, each well under a minute) and full studies that
# CI does not run (label long; scripts/test.sh runs ctest -LE long).
gtest_discover_tests(test_app DISCOVERY_MODE PRE_TEST TEST_FILTER "Validation*" PROPERTIES LABELS validation)
gtest_discover_tests(test_app DISCOVERY_MODE PRE_TEST TEST_FILTER "Long*" PROPERTIES LABELS long TIMEOUT 3600)
# The exported deck run by LAMMPS (BPM + GRANULAR): only where a LAMMPS is found (-DTANGLE_LAMMPS=PATH
# or `lmp` on PATH at configure time); label long.
find_program(TANGLE_LAMMPS lmp)
if(TANGLE_LAMMPS)
  foreach(lammps_test ExportedPairTestGivesTangleStrength ExportedBundlePullFollowsTangleForceCurve)
    add_test(NAME LammpsRun.${lammps_test} COMMAND test_app --gtest_filter=LammpsRun.${lammps_test})
    set_tests_properties(LammpsRun.${lammps_test} PROPERTIES LABELS long TIMEOUT 3600
      ENVIRONMENT "TANGLE_LAMMPS=${TANGLE_LAMMPS}")
  endforeach()
endif()

# `tangle validate --quick`, one study per test (label validation): each asserts the tolerances
# of its report section and exits 1 when one fails.
foreach(study error-time mass convergence extreme analytic paper)
  add_test(NAME validate.quick.${study}
    COMMAND $<TARGET_FILE:tangle> validate --quick --study ${study} --out ${CMAKE_CURRENT_BINARY_DIR}/validate_quick/${study})
  set_tests_properties(validate.quick.${study} PROPERTIES LABELS validation TIMEOUT 900)
endforeach()
tangle_cli_test(validate_unknown_study EXIT 2 ARGS "validate|--study|nonsense" STDERR "no such study")
tangle_cli_test(validate_quick_and_full EXIT 2 ARGS "validate|--quick|--full" STDERR "tangle: error: ")

# No source file includes a header of a layer above its own (docs/design.md §8.1).
add_test(NAME layers COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(layers PROPERTIES LABELS cli)
