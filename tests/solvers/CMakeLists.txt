# Tests of the solution paths (solvers/): executable test_solvers from tests/solvers/*.cpp; the
# collision and wall-friction tests assert the analytic benchmarks of validation/.
file(GLOB TANGLE_SOLVER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(TANGLE_SOLVER_TESTS)
  include(GoogleTest)
  find_package(GTest REQUIRED)
  add_executable(test_solvers ${TANGLE_SOLVER_TESTS})
  target_link_libraries(test_solvers PRIVATE tangle_solvers tangle_validation GTest::gtest_main)
  target_compile_options(test_solvers PRIVATE ${TANGLE_WARNINGS})
  gtest_discover_tests(test_solvers DISCOVERY_TIMEOUT 60)
endif()
