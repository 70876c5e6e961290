find_package(GTest REQUIRED)
include(GoogleTest)

# add_cli_script_test(NAME SCRIPT [ENV VAR=VALUE...] [PROPERTIES ...]): a CLI end-to-end script,
# run as `bash tests/SCRIPT CLI DATA_DIR` with ONLINESURG_DATA_DIR set (scripts that need no data
# ignore the second argument).
function(add_cli_script_test name script)
  cmake_parse_arguments(arg "" "" "ENV;PROPERTIES" ${ARGN})
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -E env ONLINESURG_DATA_DIR=${PROJECT_SOURCE_DIR}/data ${arg_ENV}
                   bash ${CMAKE_CURRENT_SOURCE_DIR}/${script} $<TARGET_FILE:onlinesurg_cli>
                   ${PROJECT_SOURCE_DIR}/data)
  if(arg_PROPERTIES)
    set_tests_properties(${name} PROPERTIES ${arg_PROPERTIES})
  endif()
endfunction()

# One test executable per component: tests/<component>/*_test.cpp -> onlinesurg_<component>_tests.
# Tests find the shared real data (Middlebury, meshes) through ONLINESURG_SHARED_DATA_DIR and skip
# cleanly when it is absent; onlinesurg_testing (tests/testing) defines it and ONLINESURG_DATA_DIR.
foreach(component IN LISTS ONLINESURG_ENABLED_COMPONENTS)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/*_test.cpp)
  if(NOT test_sources)
    continue()
  endif()
  set(target onlinesurg_${component}_tests)
  add_executable(${target} ${test_sources})
  target_link_libraries(${target} PRIVATE onlinesurg::${component} onlinesurg_testing GTest::gmock
                        GTest::gtest_main onlinesurg_warnings)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # extra.cmake may add test properties (e.g. ENVIRONMENT) through extra_test_properties.
  set(extra_test_properties "")
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/extra.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${component}/extra.cmake)
  endif()
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${component}
                       ${extra_test_properties})
endforeach()

# Tests over every component at once: tests/all/*_test.cpp -> onlinesurg_all_tests (e.g. the
# "every Options default is valid" typed test, one list of all Options structs).
file(GLOB all_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/all/*_test.cpp)
if(all_test_sources)
  add_executable(onlinesurg_all_tests ${all_test_sources})
  target_link_libraries(onlinesurg_all_tests PRIVATE onlinesurg::onlinesurg onlinesurg_testing
                        GTest::gtest_main onlinesurg_warnings)
  gtest_discover_tests(onlinesurg_all_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS all)
endif()

# The CLI end to end: exit codes, --help, --json, atomic outputs, bad input.
if(ONLINESURG_BUILD_TOOLS)
  add_cli_script_test(cli.end_to_end cli/cli_test.sh PROPERTIES LABELS cli)
  # Outputs: never over an input, committed as a set, stale and leftover files removed (issue 14).
  add_cli_script_test(cli.outputs cli/cli_outputs_test.sh PROPERTIES LABELS cli)
  # Charts (tools/plot on PLplot): each plot file a valid PNG of the expected size.
  add_cli_script_test(cli.plots cli/cli_plots_test.sh PROPERTIES LABELS cli)
  # The main job's page (issue 13): report.html self-contained, every picture decoded by
  # headless Chromium (skipped without it).
  add_cli_script_test(cli.report cli/cli_report_test.sh
                      PROPERTIES LABELS cli SKIP_RETURN_CODE 77 TIMEOUT 300)
  # Batch jobs over machines (issue 12): --shard K/N and merge equal the unsharded run.
  add_cli_script_test(cli.shard cli/cli_shard_test.sh PROPERTIES LABELS cli TIMEOUT 600)
  # --help shows the library's Options defaults (issue 15.3): the real binary against Options{}.
  add_executable(onlinesurg_cli_tests cli/help_defaults_test.cpp)
  target_link_libraries(onlinesurg_cli_tests PRIVATE onlinesurg::onlinesurg GTest::gtest_main
                        onlinesurg_warnings)
  target_compile_definitions(onlinesurg_cli_tests PRIVATE
                             ONLINESURG_CLI="$<TARGET_FILE:onlinesurg_cli>")
  add_dependencies(onlinesurg_cli_tests onlinesurg_cli)
  gtest_discover_tests(onlinesurg_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)
endif()

# Issue 14: runaway resources and nonsense inputs refused by every command (limits named).
if(ONLINESURG_BUILD_TOOLS)
  add_cli_script_test(cli.validate cli/cli_validate_test.sh PROPERTIES LABELS cli)
endif()

# Python 3.9+ (standard library only) runs the bench report tests and the hostile-input set.
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter)

# Issue 14: the hostile-input set (about 560 broken inputs against every command that reads a
# file; tests/cli/hostile_inputs.py). Release build only: under AddressSanitizer it takes too long.
if(ONLINESURG_BUILD_TOOLS AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME cli.hostile_inputs
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/hostile_inputs.py
                   $<TARGET_FILE:onlinesurg_cli> ${PROJECT_SOURCE_DIR}/data)
  set_tests_properties(cli.hostile_inputs PROPERTIES LABELS cli TIMEOUT 1800)
endif()

# The bench report package (bench/onlinesurg_bench, Python standard library only) on recorded
# benchmark JSON fixtures (bench/tests/fixtures): tables, goals and verdicts (issue 15).
add_test(NAME bench.reports
         COMMAND ${Python3_EXECUTABLE} -m unittest discover -s tests -t .
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/bench)
set_tests_properties(bench.reports PROPERTIES LABELS bench)
