cmake_minimum_required(VERSION 3.25)
project(onlinesurg VERSION 0.1.0
        DESCRIPTION "Vision-guided fine manipulation for robotic surgery, measured in situ"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ONLINESURG_BUILD_TESTS "Build the GoogleTest suites" ${PROJECT_IS_TOP_LEVEL})
option(ONLINESURG_BUILD_BENCH "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(ONLINESURG_BUILD_TOOLS "Build the onlinesurg command-line tool" ${PROJECT_IS_TOP_LEVEL})
option(ONLINESURG_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(ONLINESURG_BUILD_FUZZERS "Build the libFuzzer harnesses in tests/fuzz (clang only)" OFF)
set(ONLINESURG_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Optional real data for tests and benchmarks (middlebury/, meshes/); tests skip without it")

include(GNUInstallDirs)
include(cmake/OnlinesurgHelpers.cmake)

# Dependencies: Debian packages only, found on the system (no downloads).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(Threads REQUIRED)

# Components, lowest floor first (see DESIGN.md); each folder declares its own target.
# (program comes after the adapters below: it runs on their device interfaces.)
set(ONLINESURG_COMPONENTS core io camera robot pattern sim stereo tracking gesture control experiment)
set(ONLINESURG_ENABLED_COMPONENTS "")
foreach(component IN LISTS ONLINESURG_COMPONENTS)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/${component}/CMakeLists.txt)
    add_subdirectory(src/${component})
    list(APPEND ONLINESURG_ENABLED_COMPONENTS ${component})
  endif()
endforeach()
set(ONLINESURG_ENABLED_COMPONENTS ${ONLINESURG_ENABLED_COMPONENTS} CACHE INTERNAL "")

# Umbrella target.
add_library(onlinesurg INTERFACE)
add_library(onlinesurg::onlinesurg ALIAS onlinesurg)
foreach(component IN LISTS ONLINESURG_ENABLED_COMPONENTS)
  target_link_libraries(onlinesurg INTERFACE onlinesurg_${component})
endforeach()
install(TARGETS onlinesurg EXPORT onlinesurgTargets)

# Optional hardware adapters (each behind ONLINESURG_WITH_<DEVICE>, default OFF).
if(EXISTS ${PROJECT_SOURCE_DIR}/src/adapters/CMakeLists.txt)
  add_subdirectory(src/adapters)
endif()
# The DDS transport (ROS 2 wire format on Eclipse Cyclone DDS): AUTO builds it when CycloneDDS is
# found. Not in the umbrella target; its tests and benchmarks come from the component loops.
set(ONLINESURG_WITH_DDS AUTO CACHE STRING "onlinesurg::adapters_dds on Cyclone DDS: AUTO (when found), ON, OFF")
set_property(CACHE ONLINESURG_WITH_DDS PROPERTY STRINGS AUTO ON OFF)
if(ONLINESURG_WITH_DDS STREQUAL "ON")
  find_package(CycloneDDS REQUIRED)
elseif(ONLINESURG_WITH_DDS STREQUAL "AUTO")
  find_package(CycloneDDS QUIET)
endif()
if(NOT ONLINESURG_WITH_DDS STREQUAL "OFF" AND CycloneDDS_FOUND)
  add_subdirectory(src/adapters/dds)
  list(APPEND ONLINESURG_ENABLED_COMPONENTS adapters_dds)
  set(ONLINESURG_ENABLED_COMPONENTS ${ONLINESURG_ENABLED_COMPONENTS} CACHE INTERNAL "")
endif()
# Surgical programs (issue 13) run on the adapters' device interfaces, so they come after them;
# like the adapters they are not in the umbrella target (link onlinesurg::program).
if(EXISTS ${PROJECT_SOURCE_DIR}/src/program/CMakeLists.txt)
  add_subdirectory(src/program)
  list(APPEND ONLINESURG_ENABLED_COMPONENTS program)
  set(ONLINESURG_ENABLED_COMPONENTS ${ONLINESURG_ENABLED_COMPONENTS} CACHE INTERNAL "")
endif()
if(TARGET onlinesurg_adapters_dds)
  message(STATUS "onlinesurg: adapters_dds on Cyclone DDS ${CycloneDDS_VERSION} (ONLINESURG_WITH_DDS=${ONLINESURG_WITH_DDS})")
else()
  message(STATUS "onlinesurg: adapters_dds not built (ONLINESURG_WITH_DDS=${ONLINESURG_WITH_DDS}, CycloneDDS not found or OFF)")
endif()

if(ONLINESURG_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
# Fixtures shared by the tests and the benchmarks (not installed).
if(ONLINESURG_BUILD_TESTS OR ONLINESURG_BUILD_BENCH)
  add_subdirectory(tests/testing)
endif()
if(ONLINESURG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ONLINESURG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(ONLINESURG_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

# Install and export: find_package(onlinesurg) with one imported target per component.
install(DIRECTORY include/onlinesurg DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/onlinesurg)
install(EXPORT onlinesurgTargets NAMESPACE onlinesurg::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/onlinesurg)
include(CMakePackageConfigHelpers)
get_property(extra_dependencies GLOBAL PROPERTY ONLINESURG_EXPORTED_DEPENDENCIES)
list(JOIN extra_dependencies "\n" ONLINESURG_EXTRA_FIND_DEPENDENCIES)
configure_package_config_file(cmake/onlinesurgConfig.cmake.in
  ${PROJECT_BINARY_DIR}/onlinesurgConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/onlinesurg)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/onlinesurgConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/onlinesurgConfig.cmake
              ${PROJECT_BINARY_DIR}/onlinesurgConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/onlinesurg)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/onlinesurg)
