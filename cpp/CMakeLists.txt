# clamp's C++ factor library on its own, without Rust: the same sources build.rs compiles for the
# cxx bridge, built and installed as the CMake package `clamp_factors` with the target
# `clamp::factors`:
#
#   find_package(clamp_factors REQUIRED)
#   target_link_libraries(my_planner PRIVATE clamp::factors)
cmake_minimum_required(VERSION 3.16)
project(clamp_factors VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CLAMP_BUILD_TESTS "Build the C++ tests and register them with ctest" ON)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(ClampFindGTSAM)
# FCL for the exact collision check (clamp/collision/FclWorld.h); Debian's libfcl-dev ships the
# `fcl` CMake package.
find_package(fcl REQUIRED)

set(CLAMP_INCLUDE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../include")
# Every cpp/<concept>/*.cpp is part of the library (build.rs compiles the same set for Rust);
# cpp/bridge/ is the Rust bridge and cpp/tests/ the tests.
file(GLOB CLAMP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
list(FILTER CLAMP_SOURCES EXCLUDE REGEX "/(tests|bridge)/")
add_library(clamp_factors ${CLAMP_SOURCES})
add_library(clamp::factors ALIAS clamp_factors)
set_target_properties(clamp_factors PROPERTIES
  EXPORT_NAME factors
  POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION})
target_include_directories(clamp_factors PUBLIC
  $<BUILD_INTERFACE:${CLAMP_INCLUDE_ROOT}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(clamp_factors PUBLIC clamp::gtsam fcl)
target_compile_options(clamp_factors PRIVATE -Wall -Wextra -Wno-deprecated-declarations)

include(CMakePackageConfigHelpers)
set(CLAMP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/clamp_factors)

install(TARGETS clamp_factors EXPORT clamp_factorsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CLAMP_INCLUDE_ROOT}/clamp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT clamp_factorsTargets NAMESPACE clamp:: DESTINATION ${CLAMP_CMAKE_DIR})
configure_package_config_file(cmake/clamp_factorsConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/clamp_factorsConfig.cmake
  INSTALL_DESTINATION ${CLAMP_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/clamp_factorsConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/clamp_factorsConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/clamp_factorsConfigVersion.cmake
  cmake/ClampFindGTSAM.cmake
  DESTINATION ${CLAMP_CMAKE_DIR})

if(CLAMP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
