cmake_minimum_required(VERSION 3.18)
project(liggghts_hearth CXX)

set(CMAKE_CXX_STANDARD 11)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(MPI REQUIRED COMPONENTS CXX)
find_path(LIGGGHTS_INCLUDE_DIR lammps.h PATH_SUFFIXES liggghts
          HINTS /usr/include REQUIRED)
find_library(LIGGGHTS_LIBRARY NAMES liggghts REQUIRED)
message(STATUS "LIGGGHTS headers: ${LIGGGHTS_INCLUDE_DIR}, library: ${LIGGGHTS_LIBRARY}")

# The plugin's fix styles, as an object library shared by the launcher and tests.
file(GLOB HEARTH_PLUGIN_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/liggghts_plugin/src/*.cpp)
add_library(hearth_plugin STATIC ${HEARTH_PLUGIN_SOURCES})
target_include_directories(hearth_plugin PUBLIC
  ${CMAKE_SOURCE_DIR}/liggghts_plugin/src ${LIGGGHTS_INCLUDE_DIR})
target_link_libraries(hearth_plugin PUBLIC ${LIGGGHTS_LIBRARY} MPI::MPI_CXX)
target_compile_options(hearth_plugin PRIVATE -Wall -Wextra -Wno-unused-parameter)

add_executable(liggghts-hearth liggghts_plugin/launcher/liggghts_hearth.cpp)
target_link_libraries(liggghts-hearth PRIVATE hearth_plugin)
set_target_properties(liggghts-hearth PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

enable_testing()
find_package(GTest REQUIRED)
file(GLOB HEARTH_UNIT_TESTS CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/tests/liggghts_plugin/test_*.cpp)
if(HEARTH_UNIT_TESTS)
  add_executable(hearth_unit_tests ${HEARTH_UNIT_TESTS})
  target_link_libraries(hearth_unit_tests PRIVATE hearth_plugin GTest::gtest GTest::gtest_main)
  include(GoogleTest)
  gtest_discover_tests(hearth_unit_tests)
endif()
