cmake_minimum_required(VERSION 3.20)
project(tangle VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
# No fused multiply-add contraction: the kernels cloned for wider instruction sets
# (docs/design.md §5.9) must round as the baseline code does.
add_compile_options(-ffp-contract=off)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(TANGLE_BUILD_TESTS "Build the test suite" ON)
option(TANGLE_BUILD_BENCH "Build the benchmarks" ON)

# --- Dependencies (Debian 12 packages only; see scripts/install-deps.sh) ---
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CHOLMOD REQUIRED)                      # cmake/FindCHOLMOD.cmake
find_package(Ceres 2.1 REQUIRED)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS kinsol nvecserial sunlinsolklu sunmatrixsparse)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
include(FindPlotPython)                             # cmake/FindPlotPython.cmake

set(TANGLE_WARNINGS -Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
  # GCC 12 at -O3 reports a false "may be used uninitialized" inside Eigen's sparse-matrix
  # copy (Eigen/src/Core/util/Memory.h smart_copy); the code it points at is Eigen's.
  list(APPEND TANGLE_WARNINGS -Wno-maybe-uninitialized)
endif()

# --- The ground (src/): state, scene, shapes, builder, neighbour search, I/O, analysis ---
# Layers from the ground up, each including only those below it (docs/design.md §8.1;
# tests/check_layers.cmake enforces it): src/, models/, solvers/, protocols/, validation/ and
# bench/, cli/.
file(GLOB TANGLE_CORE_SOURCES CONFIGURE_DEPENDS
  src/core/*.cpp src/io/*.cpp src/scene/*.cpp src/scene/shapes/*.cpp src/build/*.cpp src/analysis/*.cpp)
add_library(tangle_core STATIC ${TANGLE_CORE_SOURCES})
target_include_directories(tangle_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(tangle_core PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX Threads::Threads Ceres::ceres)
target_compile_options(tangle_core PRIVATE ${TANGLE_WARNINGS})
target_compile_definitions(tangle_core PUBLIC
  TANGLE_VERSION="${PROJECT_VERSION}"
  TANGLE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  TANGLE_PLOT_PYTHON="${TANGLE_PLOT_PYTHON}")

# Text files compiled into the binary: the default scene and the plot script.
function(tangle_embed_text function_name source)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${source} EMBED_TEXT)
  # Read at configure time: an edit of the source must configure again.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${source})
  set(EMBED_FUNCTION ${function_name})
  set(EMBED_SOURCE ${source})
  configure_file(cmake/embed_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/${function_name}.cpp @ONLY)
  target_sources(tangle_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/${function_name}.cpp)
endfunction()
tangle_embed_text(default_scene_text configs/pair_strength.toml)
tangle_embed_text(plot_script_text scripts/plot_csv.py)
tangle_embed_text(render_script_text scripts/render_snapshot.py)

# One static library per layer; a layer without sources yet is an interface library.
function(tangle_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;DEPENDS" ${ARGN})
  file(GLOB _sources CONFIGURE_DEPENDS ${L_SOURCES})
  if(_sources)
    add_library(${name} STATIC ${_sources})
    target_link_libraries(${name} PUBLIC ${L_DEPENDS})
    target_compile_options(${name} PRIVATE ${TANGLE_WARNINGS})
  else()
    add_library(${name} INTERFACE)
    target_link_libraries(${name} INTERFACE ${L_DEPENDS})
  endif()
endfunction()

# Physical terms (models/), solution paths (solvers/), protocols and runs (protocols/), and the
# studies (validation/) that run them.
tangle_layer(tangle_models SOURCES models/*.cpp models/normal_laws/*.cpp DEPENDS tangle_core)
tangle_layer(tangle_solvers SOURCES solvers/*.cpp DEPENDS tangle_models CHOLMOD::CHOLMOD Ceres::ceres
  SUNDIALS::kinsol SUNDIALS::nvecserial SUNDIALS::sunlinsolklu SUNDIALS::sunmatrixsparse)
tangle_layer(tangle_protocols SOURCES protocols/*.cpp DEPENDS tangle_solvers)
tangle_layer(tangle_validation SOURCES validation/*.cpp DEPENDS tangle_protocols)

# --- The command-line tool (cli/; main.cpp is the only user of CLI11) ---
# The commands beside the parser are a library, so that tests can drive them.
add_library(tangle_cli STATIC cli/analyze.cpp cli/lammps.cpp cli/sweep.cpp cli/versions.cpp)
target_link_libraries(tangle_cli PUBLIC tangle_validation)
target_compile_options(tangle_cli PRIVATE ${TANGLE_WARNINGS})
add_executable(tangle cli/main.cpp)
target_link_libraries(tangle PRIVATE tangle_cli CLI11::CLI11)
target_compile_options(tangle PRIVATE ${TANGLE_WARNINGS})

if(TANGLE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(tests/solvers)
endif()
if(TANGLE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
