cmake_minimum_required(VERSION 3.20)
project(reodesic VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(REODESIC_STRICT "Treat compiler warnings as errors" OFF)
option(REODESIC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(REODESIC_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
# Boost headers only: Boost.Heap for the Dijkstra frontier, Boost.Sort (spreadsort) for the edge graph and stage 0.
find_package(Boost 1.74 REQUIRED)
# Spectra is header-only; Debian ships its CMake config.
find_package(Spectra REQUIRED)

set(REODESIC_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wno-unused-parameter)
if(REODESIC_STRICT)
  list(APPEND REODESIC_WARNINGS -Werror)
endif()

# One library: one folder per pipeline stage under src/ and include/reodesic/.
file(GLOB_RECURSE REODESIC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(reodesic_lib ${REODESIC_SOURCES})
set_target_properties(reodesic_lib PROPERTIES OUTPUT_NAME reodesic)
target_include_directories(reodesic_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(reodesic_lib
  PUBLIC Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE Spectra::Spectra Boost::headers)
target_compile_options(reodesic_lib PRIVATE ${REODESIC_WARNINGS})
# The HTML report viewer (viewer/): bundled by npm + esbuild when node exists, embedded as a source.
include(viewer/bundle.cmake)

# The command-line tool: build/reodesic
file(GLOB REODESIC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cpp)
add_executable(reodesic ${REODESIC_APP_SOURCES})
target_link_libraries(reodesic PRIVATE reodesic_lib CLI11::CLI11)
target_compile_options(reodesic PRIVATE ${REODESIC_WARNINGS})
set_target_properties(reodesic PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(REODESIC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(REODESIC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
