cmake_minimum_required(VERSION 3.25)
project(smg VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2")

option(SMG_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SMG_BUILD_BENCH "Build the Google Benchmark programs" ON)

find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenMP REQUIRED)
find_package(date REQUIRED)  # libhowardhinnant-date-dev: header-only date/date.h
# libcsv-dev ships no CMake config.
find_path(CSV_INCLUDE_DIR csv.h REQUIRED)
find_library(CSV_LIBRARY csv REQUIRED)

# The library: every .cpp under src/smg except the CLI and the tests.
file(GLOB_RECURSE SMG_LIB_SOURCES CONFIGURE_DEPENDS src/smg/*.cpp)
list(FILTER SMG_LIB_SOURCES EXCLUDE REGEX "_test\\.cpp$")
list(FILTER SMG_LIB_SOURCES EXCLUDE REGEX "/cli/")
add_library(smg_core STATIC ${SMG_LIB_SOURCES})
target_include_directories(smg_core PUBLIC src)
target_compile_options(smg_core PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(smg_core PUBLIC fmt::fmt nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
                               PRIVATE tomlplusplus::tomlplusplus date::date ${CSV_LIBRARY})
target_include_directories(smg_core PRIVATE ${CSV_INCLUDE_DIR})

# The command-line tool.
file(GLOB SMG_CLI_SOURCES CONFIGURE_DEPENDS src/smg/cli/*.cpp)
list(FILTER SMG_CLI_SOURCES EXCLUDE REGEX "_test\\.cpp$")
add_executable(smg ${SMG_CLI_SOURCES})
target_compile_options(smg PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(smg PRIVATE smg_core CLI11::CLI11)
# smg report runs the plotting script of the source tree it was built from (or --plotter).
target_compile_definitions(smg PRIVATE SMG_PLOTTER_DEFAULT="${CMAKE_SOURCE_DIR}/python/smg_plots.py")

if(SMG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB_RECURSE SMG_TEST_SOURCES CONFIGURE_DEPENDS src/smg/*_test.cpp tests/*_test.cpp)
  add_executable(smg_tests ${SMG_TEST_SOURCES})
  target_include_directories(smg_tests PRIVATE tests)
  target_link_libraries(smg_tests PRIVATE smg_core GTest::gtest_main)
  target_compile_definitions(smg_tests PRIVATE
    SMG_BINARY="$<TARGET_FILE:smg>"
    SMG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(smg_tests smg)
  gtest_discover_tests(smg_tests DISCOVERY_TIMEOUT 60)
endif()

if(SMG_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB SMG_BENCH_SOURCES CONFIGURE_DEPENDS bench/bench_*.cpp)
  add_executable(smg_bench ${SMG_BENCH_SOURCES})
  target_link_libraries(smg_bench PRIVATE smg_core benchmark::benchmark_main)
  target_compile_definitions(smg_bench PRIVATE SMG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # The floor program of `smg solve --out` (bench/floor_ratio.sh runs both).
  add_executable(smg_floor bench/floor_solve.cpp)
  target_include_directories(smg_floor PRIVATE src)
  target_compile_options(smg_floor PRIVATE -Wall -Wextra -Wpedantic)
  target_link_libraries(smg_floor PRIVATE tomlplusplus::tomlplusplus)
endif()
