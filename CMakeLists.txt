cmake_minimum_required(VERSION 3.25)
project(smg VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Stackelberg Markov games for real-time electricity pricing")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the library also goes into the Python module
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

# The plain build of the tool needs neither GoogleTest nor Benchmark; scripts/setup.sh turns
# them on when they are installed.
option(SMG_BUILD_TESTS "Build the GoogleTest suite" OFF)
option(SMG_BUILD_BENCH "Build the Google Benchmark programs" OFF)
# CI's second build (scripts/test.sh sanitize, scripts/fuzz.sh: build-asan/ with clang-14):
# the whole suite under AddressSanitizer and UndefinedBehaviorSanitizer with libstdc++'s
# assertions (bounds-checked operator[]), and the libFuzzer targets of fuzz/.
option(SMG_SANITIZE "Build everything with -fsanitize=address,undefined and _GLIBCXX_ASSERTIONS" OFF)
option(SMG_BUILD_FUZZERS "Also build the libFuzzer targets in fuzz/ (needs clang; implies SMG_SANITIZE)" OFF)
# `mpirun -np R smg ...` (docs/parallel.md): on by default when Open MPI is installed
# (libopenmpi-dev); the build without it keeps working (one process).
set(MPI_CXX_SKIP_MPICXX ON)  # the C API from C++, not the deprecated C++ bindings
find_package(MPI COMPONENTS CXX QUIET)
option(SMG_MPI "Build the smg program with the MPI backend (util/mpi_process_group.cpp)" ${MPI_CXX_FOUND})
if(SMG_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "SMG_MPI=ON needs MPI's C library and headers: apt-get install libopenmpi-dev openmpi-bin")
endif()

if(SMG_SANITIZE OR SMG_BUILD_FUZZERS)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
                      -D_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SMG_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SMG_BUILD_FUZZERS needs clang (libFuzzer): configure a separate build directory with "
                        "CXX=clang++-14 (scripts/fuzz.sh does)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage for libFuzzer; harmless in the other programs
endif()

# The Python module (`import smg`, docs/python.md) needs pybind11 and Python's development
# files: on by default when both are found (scripts/setup.sh installs them and turns it on).
# The Python is Debian's /usr/bin/python3 (it sees python3-numpy and python3-pandas) unless
# -DPython3_EXECUTABLE=... names another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(Python3_Development.Module_FOUND AND pybind11_FOUND)
  set(SMG_PYTHON_DEFAULT ON)
else()
  set(SMG_PYTHON_DEFAULT OFF)
endif()
option(SMG_BUILD_PYTHON "Build the Python module (needs pybind11-dev, python3-dev)" ${SMG_PYTHON_DEFAULT})

include(GNUInstallDirs)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenMP REQUIRED)
find_package(date REQUIRED)  # libhowardhinnant-date-dev: header-only date/date.h
# libnlopt-cxx-dev: the C++ header nlopt.hpp over the C library NLopt::nlopt (libnlopt-dev).
find_package(NLopt REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # libssl-dev: SHA-256 of the inputs in results' metadata
# coinor-libclp-dev: the LP of the CCE band (leader/cce_band.hpp); its pkg-config file gives the libraries.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CLP REQUIRED clp)
# libcsv-dev ships no CMake config.
find_path(CSV_INCLUDE_DIR csv.h REQUIRED)
find_library(CSV_LIBRARY csv REQUIRED)

# Warnings on every target: the library, the tool, the tests and the benchmarks.
set(SMG_WARNINGS -Wall -Wextra -Wpedantic)

# The version and git revision, refreshed at every build (cmake/build_info.cmake).
set(SMG_GENERATED_DIR "${CMAKE_CURRENT_BINARY_DIR}/generated")
add_custom_target(smg_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT_DIR=${SMG_GENERATED_DIR}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${SMG_GENERATED_DIR}/smg_build_info.hpp
  COMMENT "smg version and git revision")

# The library: every .cpp under src/smg except the CLI and the tests.
file(GLOB_RECURSE SMG_LIB_SOURCES CONFIGURE_DEPENDS src/smg/*.cpp)
list(FILTER SMG_LIB_SOURCES EXCLUDE REGEX "_test\\.cpp$")
list(FILTER SMG_LIB_SOURCES EXCLUDE REGEX "/cli/")
list(FILTER SMG_LIB_SOURCES EXCLUDE REGEX "/mpi_process_group\\.cpp$")  # the smg program's, with SMG_MPI
add_library(smg_core STATIC ${SMG_LIB_SOURCES})
add_library(smg::smg_core ALIAS smg_core)
add_dependencies(smg_core smg_build_info)
target_include_directories(smg_core PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/src>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(smg_core PRIVATE ${CSV_INCLUDE_DIR} ${SMG_GENERATED_DIR})
target_compile_options(smg_core PRIVATE ${SMG_WARNINGS})
target_link_libraries(smg_core PUBLIC fmt::fmt nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
                               PRIVATE tomlplusplus::tomlplusplus date::date NLopt::nlopt OpenSSL::Crypto
                                       ${CSV_LIBRARY} ${CLP_LINK_LIBRARIES})
target_include_directories(smg_core SYSTEM PRIVATE ${CLP_INCLUDE_DIRS})
# smg report finds its plotting script beside an installed binary, else in this source tree.
set_property(SOURCE src/smg/results/plotter.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             SMG_PLOTTER_SOURCE="${CMAKE_SOURCE_DIR}/python/smg/plots.py")

# The command-line tool: its sub-commands (also linked into the fuzz targets), and main.
file(GLOB SMG_CLI_SOURCES CONFIGURE_DEPENDS src/smg/cli/*.cpp)
list(FILTER SMG_CLI_SOURCES EXCLUDE REGEX "_test\\.cpp$")
list(FILTER SMG_CLI_SOURCES EXCLUDE REGEX "/main\\.cpp$")
add_library(smg_cli STATIC ${SMG_CLI_SOURCES})
target_compile_options(smg_cli PRIVATE ${SMG_WARNINGS})
target_link_libraries(smg_cli PUBLIC smg_core CLI11::CLI11)
add_executable(smg src/smg/cli/main.cpp)
target_compile_options(smg PRIVATE ${SMG_WARNINGS})
target_link_libraries(smg PRIVATE smg_cli)
if(SMG_MPI)
  target_sources(smg PRIVATE src/smg/util/mpi_process_group.cpp)
  target_compile_definitions(smg PRIVATE SMG_WITH_MPI)
  target_link_libraries(smg PRIVATE MPI::MPI_CXX)
endif()

# The manual page smg.1, made from the program's own help (scripts/man_page.sh, Debian help2man):
# built with the program when help2man is installed, and installed to share/man/man1.
find_program(SMG_HELP2MAN help2man)
if(SMG_HELP2MAN)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/smg.1
                     COMMAND ${CMAKE_SOURCE_DIR}/scripts/man_page.sh $<TARGET_FILE:smg> ${CMAKE_CURRENT_BINARY_DIR}/smg.1
                     DEPENDS smg ${CMAKE_SOURCE_DIR}/scripts/man_page.sh VERBATIM)
  add_custom_target(man ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/smg.1)
endif()

if(SMG_BUILD_PYTHON)
  include(cmake/python_module.cmake)
endif()

if(SMG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB_RECURSE SMG_TEST_SOURCES CONFIGURE_DEPENDS src/smg/*_test.cpp tests/*_test.cpp)
  add_executable(smg_tests ${SMG_TEST_SOURCES})
  target_include_directories(smg_tests PRIVATE tests)
  target_compile_options(smg_tests PRIVATE ${SMG_WARNINGS})
  target_link_libraries(smg_tests PRIVATE smg_core GTest::gtest_main)
  target_compile_definitions(smg_tests PRIVATE
    SMG_BINARY="$<TARGET_FILE:smg>"
    SMG_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SMG_BUILD_DIR="${CMAKE_BINARY_DIR}")
  add_dependencies(smg_tests smg)
  # The report suites share their `smg report` runs: each is a ctest fixture (tests/report_fixture.sh
  # into build/test-fixtures/NAME) that every test of the suite reads (tests/report_checks.hpp,
  # shared_report, which checks the arguments), instead of running it in each test's process.
  set(SMG_REPORT_FIXTURES ${CMAKE_BINARY_DIR}/test-fixtures)
  function(smg_report_fixture fixture name)  # ARGN: the arguments of smg, as the suite gives them
    add_test(NAME ReportFixture.${name}
             COMMAND ${CMAKE_SOURCE_DIR}/tests/report_fixture.sh ${SMG_REPORT_FIXTURES}/${name} $<TARGET_FILE:smg> ${ARGN})
    set_tests_properties(ReportFixture.${name} PROPERTIES FIXTURES_SETUP ${fixture})
  endfunction()
  smg_report_fixture(report_command example2 report ${CMAKE_SOURCE_DIR}/scenarios/example2_50_users.toml --quiet)
  smg_report_fixture(report_learning example3 report ${CMAKE_SOURCE_DIR}/scenarios/example3_3_users.toml --seed 3
                     --plotter ${CMAKE_SOURCE_DIR}/tests/stub_plots.py --quiet)
  smg_report_fixture(report_learning example5 report ${CMAKE_SOURCE_DIR}/scenarios/example5_2_users.toml --quiet)
  smg_report_fixture(report_pricing example5_priced report ${CMAKE_SOURCE_DIR}/tests/data/example5_priced.toml --quiet)
  gtest_discover_tests(smg_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-ReportCommand.*:PlotsScript.*:ReportLearning.*:ReportPricing.*")
  gtest_discover_tests(smg_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "ReportCommand.*:PlotsScript.*"
                       PROPERTIES FIXTURES_REQUIRED report_command ENVIRONMENT SMG_REPORT_FIXTURES=${SMG_REPORT_FIXTURES})
  gtest_discover_tests(smg_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "ReportLearning.*"
                       PROPERTIES FIXTURES_REQUIRED report_learning ENVIRONMENT SMG_REPORT_FIXTURES=${SMG_REPORT_FIXTURES})
  gtest_discover_tests(smg_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "ReportPricing.*"
                       PROPERTIES FIXTURES_REQUIRED report_pricing ENVIRONMENT SMG_REPORT_FIXTURES=${SMG_REPORT_FIXTURES})
  # The dependency rule of src/smg (docs/architecture.md): the tree follows it, and a back-edge fails it.
  add_test(NAME Layers.IncludesFollowTheDependencyRule
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/layers/check_layers.py ${CMAKE_SOURCE_DIR}/src/smg)
  add_test(NAME Layers.ABackEdgeFailsTheCheck
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/layers/check_layers.py ${CMAKE_SOURCE_DIR}/src/smg
                   --add storage_game/stage_kernel.hpp:smg/leader/leader_payoff.hpp)
  add_test(NAME Layers.ArchitectureDocShowsTheGraph
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/layers/check_layers.py ${CMAKE_SOURCE_DIR}/src/smg
                   --doc ${CMAKE_SOURCE_DIR}/docs/architecture.md)
  set_tests_properties(Layers.ABackEdgeFailsTheCheck PROPERTIES
                       PASS_REGULAR_EXPRESSION "storage_game/stage_kernel.hpp:[0-9]+: storage_game/ includes leader/, which is above it")
  if(SMG_HELP2MAN)  # every command and every flag of its help is in the manual page
    add_test(NAME ManPage.ListsEveryCommandAndEveryFlag
             COMMAND ${CMAKE_SOURCE_DIR}/tests/man/check_man_page.sh $<TARGET_FILE:smg> ${CMAKE_CURRENT_BINARY_DIR}/smg.1)
  endif()
  # mpirun -np 1, 2, 3 against the run without MPI, and faults (tests/mpi/mpi_runs.py, docs/parallel.md).
  if(SMG_MPI)
    foreach(pair "solve:DemandGameSolveHasTheSameBytesForOneTwoThreeProcesses"
                 "learn:LearnHasTheSameBytesForOneTwoThreeProcesses" "classes:TenThousandClassesHaveTheSameBytes"
                 "shards:ProcessesHoldingOnlyTheirClassesWriteTheSameBytes"
                 "price:PricingGridHasTheSameBytes" "evaluate:EvaluationHasTheSameBytes"
                 "evaluate-shards:EvaluationOfProcessesReadingOnlyTheirClassesHasTheSameBytes"
                 "bound-shards:BoundOfProcessesHoldingOnlyTheirClassesHasTheSameBytes"
                 "bad-shard:OneProcessRefusedEndsEveryProcessWithOneMessage"
                 "sigterm:SigtermToMpirunEndsEveryProcessAndLeavesNoOutput" "killed:AKilledProcessEndsTheRun"
                 "resume:ResumeUnderMpirunIsRefusedAndKeepsTheJournal")
      string(REPLACE ":" ";" pair "${pair}")
      list(GET pair 0 case)
      list(GET pair 1 name)
      add_test(NAME Mpi.${name} COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/mpi/mpi_runs.py
               $<TARGET_FILE:smg> ${MPIEXEC_EXECUTABLE} ${CMAKE_SOURCE_DIR} ${case})
      set_tests_properties(Mpi.${name} PROPERTIES TIMEOUT 600 PROCESSORS 2 RUN_SERIAL ON)
    endforeach()
  else()
    # A build without MPI started by mpirun (its environment says so) refuses to run R whole jobs.
    add_test(NAME Mpi.ABuildWithoutMpiRefusesToRunAsOneOfSeveralProcesses
             COMMAND ${CMAKE_COMMAND} -E env OMPI_COMM_WORLD_SIZE=2 $<TARGET_FILE:smg> solve
                     ${CMAKE_SOURCE_DIR}/scenarios/example5_2_users.toml)
    set_tests_properties(Mpi.ABuildWithoutMpiRefusesToRunAsOneOfSeveralProcesses PROPERTIES
                         PASS_REGULAR_EXPRESSION "started as one of 2 processes \\(mpirun\\), but this smg was built without MPI")
  endif()
  # cmake --install, find_package(smg) from a consumer project, a relocated smg report.
  add_test(NAME Install.ConsumerFindsThePackageAndRelocatedReportFindsItsPlotter
           COMMAND ${CMAKE_SOURCE_DIR}/tests/install/check_install.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
endif()

if(SMG_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB SMG_BENCH_SOURCES CONFIGURE_DEPENDS bench/bench_*.cpp)
  add_executable(smg_bench ${SMG_BENCH_SOURCES})
  target_compile_options(smg_bench PRIVATE ${SMG_WARNINGS})
  target_link_libraries(smg_bench PRIVATE smg_core benchmark::benchmark_main)
  target_compile_definitions(smg_bench PRIVATE SMG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # The floor program of `smg solve --out` (bench/floor_ratio.sh runs both).
  add_executable(smg_floor bench/floor_solve.cpp)
  target_include_directories(smg_floor PRIVATE src)
  target_compile_options(smg_floor PRIVATE -Wall -Wextra -Wpedantic)
  target_link_libraries(smg_floor PRIVATE tomlplusplus::tomlplusplus)
endif()

if(SMG_BUILD_FUZZERS)
  # fuzz/fuzz_NAME.cpp → fuzz_NAME, run by scripts/fuzz.sh on fuzz/corpus/NAME.
  file(GLOB SMG_FUZZ_SOURCES CONFIGURE_DEPENDS fuzz/fuzz_*.cpp)
  foreach(source ${SMG_FUZZ_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE smg_cli)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(${name} PRIVATE SMG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endforeach()
endif()

# cmake --install: the tool, the library with its headers and a CMake package
# (find_package(smg) → smg::smg_core), the plotting script and the docs.
include(CMakePackageConfigHelpers)
install(TARGETS smg RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS smg_core EXPORT smgTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# Only the public headers (cmake/public_headers.cmake): the job API and what it includes.
include(cmake/public_headers.cmake)
smg_public_headers(SMG_PUBLIC_HEADERS)
foreach(header ${SMG_PUBLIC_HEADERS})
  get_filename_component(dir ${header} DIRECTORY)
  install(FILES src/${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${dir})
endforeach()
install(EXPORT smgTargets NAMESPACE smg:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/smg)
configure_package_config_file(cmake/smgConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/smgConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/smg)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/smgConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/smgConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/smgConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/smg)
install(FILES python/smg/plots.py DESTINATION ${CMAKE_INSTALL_DATADIR}/smg)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md LICENSE CITATION.cff DESTINATION ${CMAKE_INSTALL_DOCDIR} OPTIONAL)
if(SMG_HELP2MAN)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/smg.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
