# A project that uses an installed smg through find_package (tests/install/check_install.sh).
cmake_minimum_required(VERSION 3.25)
project(smg_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(smg 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE smg::smg_core)
