find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per component: tests/<component>/*_test.cpp -> onlinesurg_<component>_tests.
# Tests find the shared real data (Middlebury, meshes) through ONLINESURG_SHARED_DATA_DIR and skip
# cleanly when it is absent.
foreach(component IN LISTS ONLINESURG_ENABLED_COMPONENTS)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/*_test.cpp)
  if(NOT test_sources)
    continue()
  endif()
  set(target onlinesurg_${component}_tests)
  add_executable(${target} ${test_sources})
  target_link_libraries(${target} PRIVATE onlinesurg::${component} GTest::gmock GTest::gtest_main
                        onlinesurg_warnings)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE
    ONLINESURG_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    ONLINESURG_SHARED_DATA_DIR="${ONLINESURG_SHARED_DATA_DIR}")
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/extra.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${component}/extra.cmake)
  endif()
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${component})
endforeach()

# The CLI end to end: exit codes, --help, --json, atomic outputs, bad input.
if(ONLINESURG_BUILD_TOOLS)
  add_test(NAME cli.end_to_end
           COMMAND ${CMAKE_COMMAND} -E env ONLINESURG_DATA_DIR=${PROJECT_SOURCE_DIR}/data
                   bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:onlinesurg_cli>
                   ${PROJECT_SOURCE_DIR}/data)
  set_tests_properties(cli.end_to_end PROPERTIES LABELS cli)
  # Outputs: never over an input, committed as a set, stale and leftover files removed (issue 14).
  add_test(NAME cli.outputs
           COMMAND ${CMAKE_COMMAND} -E env ONLINESURG_DATA_DIR=${PROJECT_SOURCE_DIR}/data
                   bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_outputs_test.sh
                   $<TARGET_FILE:onlinesurg_cli> ${PROJECT_SOURCE_DIR}/data)
  set_tests_properties(cli.outputs PROPERTIES LABELS cli)
  # Charts (tools/plot on PLplot): each plot file a valid PNG of the expected size.
  add_test(NAME cli.plots COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_plots_test.sh
                                  $<TARGET_FILE:onlinesurg_cli>)
  set_tests_properties(cli.plots PROPERTIES LABELS cli)
endif()

# Issue 14: runaway resources and nonsense inputs refused by every command (limits named).
if(ONLINESURG_BUILD_TOOLS)
  add_test(NAME cli.validate
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_validate_test.sh
                   $<TARGET_FILE:onlinesurg_cli> ${PROJECT_SOURCE_DIR}/data)
  set_tests_properties(cli.validate PROPERTIES LABELS cli)
endif()
