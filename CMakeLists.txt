cmake_minimum_required(VERSION 3.18...3.31)
project(cmaplan VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(DEFINED SKBUILD)
  set(_cmaplan_default_python ON)
else()
  set(_cmaplan_default_python OFF)
endif()
option(CMAPLAN_BUILD_PYTHON "Build the pybind11 module" ${_cmaplan_default_python})
option(CMAPLAN_BUILD_TESTS "Build the C++ test suite (gtest, CTest)" OFF)
option(CMAPLAN_BUILD_BENCH "Build the cmaplan-bench binary" ON)
option(CMAPLAN_SANITIZE "Build with AddressSanitizer and UBSan (scripts/sanitize.sh)" OFF)
option(CMAPLAN_BUILD_FUZZ "Build the libFuzzer targets in bench/fuzz (clang; scripts/fuzz.sh)" OFF)

# Undefined behaviour aborts (a test fails) instead of printing and going on. Meant for the core,
# the C++ tests and the fuzz targets: the Python module would need the sanitizer runtimes preloaded
# into the interpreter.
if(CMAPLAN_SANITIZE OR CMAPLAN_BUILD_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  set(CMAPLAN_SANITIZER_ENV
      "ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
      "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tests/sanitizers/ubsan.supp"
      "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tests/sanitizers/lsan.supp")
endif()
if(CMAPLAN_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CMAPLAN_BUILD_FUZZ needs clang (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage feedback from the core as well
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)
find_package(fcl 0.7 REQUIRED)
find_package(ompl REQUIRED)
find_package(Threads REQUIRED)

# The shipped robot descriptions are compiled into the library so that the C++ bench binary and the
# tests find them wherever they are installed.
set(CMAPLAN_URDF_DIR ${CMAKE_CURRENT_SOURCE_DIR}/urdf)
file(GLOB CMAPLAN_URDF_FILES CONFIGURE_DEPENDS ${CMAPLAN_URDF_DIR}/*.urdf ${CMAPLAN_URDF_DIR}/*.yaml)
set(CMAPLAN_BUILTIN_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_robots.cpp)
add_custom_command(
  OUTPUT ${CMAPLAN_BUILTIN_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAPLAN_BUILTIN_CPP} -DURDF_DIR=${CMAPLAN_URDF_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_urdf.cmake
  DEPENDS ${CMAPLAN_URDF_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_urdf.cmake
  COMMENT "Embedding shipped URDF files and their descriptions")

file(GLOB_RECURSE CMAPLAN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp)
add_library(cmaplan_core STATIC ${CMAPLAN_SOURCES} ${CMAPLAN_BUILTIN_CPP})
target_include_directories(cmaplan_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src ${orocos_kdl_INCLUDE_DIRS} ${OMPL_INCLUDE_DIRS})
target_link_libraries(cmaplan_core
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE urdfdom::urdfdom_model console_bridge::console_bridge fcl ${orocos_kdl_LIBRARIES} ${OMPL_LIBRARIES})
target_compile_options(cmaplan_core PRIVATE -Wall -Wextra)
# Hidden symbols: the module's copies of template code (Eigen's decompositions, say) must not stand in
# for the same code in the system libraries it loads (FCL, OMPL), which may be compiled with other
# options, nor theirs for ours (an Eigen JacobiSVD instantiated in this library once took the place of
# FCL's own and failed FCL's assertions).
set_target_properties(cmaplan_core PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                              VISIBILITY_INLINES_HIDDEN ON)

if(CMAPLAN_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB CMAPLAN_BINDINGS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/bindings/*.cpp)
  # NO_EXTRAS: no link-time optimisation, which would triple the module's link time.
  pybind11_add_module(_core MODULE NO_EXTRAS ${CMAPLAN_BINDINGS})
  set_target_properties(_core PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_libraries(_core PRIVATE cmaplan_core)
  install(TARGETS _core DESTINATION cmaplan)
  install(DIRECTORY ${CMAPLAN_URDF_DIR}/ DESTINATION cmaplan/urdf)
endif()

if(CMAPLAN_BUILD_BENCH)
  file(GLOB CMAPLAN_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/cpp/*.cpp)
  add_executable(cmaplan-bench ${CMAPLAN_BENCH_SOURCES})
  target_include_directories(cmaplan-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(cmaplan-bench PRIVATE cmaplan_core fcl ${orocos_kdl_LIBRARIES})
  if(DEFINED SKBUILD_SCRIPTS_DIR)
    install(TARGETS cmaplan-bench DESTINATION ${SKBUILD_SCRIPTS_DIR})
  else()
    install(TARGETS cmaplan-bench DESTINATION bin)
  endif()
endif()

if(CMAPLAN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB CMAPLAN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/*.cpp)
  add_executable(cmaplan_tests ${CMAPLAN_TEST_SOURCES})
  target_include_directories(cmaplan_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src
                             ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(cmaplan_tests PRIVATE cmaplan_core GTest::gtest_main ${orocos_kdl_LIBRARIES})
  target_compile_definitions(cmaplan_tests PRIVATE CMAPLAN_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tests/data")
  if(CMAPLAN_SANITIZER_ENV)
    gtest_discover_tests(cmaplan_tests DISCOVERY_TIMEOUT 120 PROPERTIES ENVIRONMENT "${CMAPLAN_SANITIZER_ENV}")
  else()
    gtest_discover_tests(cmaplan_tests DISCOVERY_TIMEOUT 60)
  endif()
endif()

if(CMAPLAN_BUILD_FUZZ)
  file(GLOB CMAPLAN_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/fuzz/fuzz_*.cpp)
  foreach(source ${CMAPLAN_FUZZ_SOURCES})
    get_filename_component(target ${source} NAME_WE)
    add_executable(${target} ${source})
    target_link_libraries(${target} PRIVATE cmaplan_core)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
