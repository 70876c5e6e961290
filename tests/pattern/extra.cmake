# The `pattern` commands end to end (exit codes, --json, outputs, inputs never overwritten).
if(ONLINESURG_BUILD_TOOLS)
  add_test(NAME pattern.cli_pattern
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pattern/cli_pattern_test.sh
                   $<TARGET_FILE:onlinesurg_cli>)
  set_tests_properties(pattern.cli_pattern PROPERTIES LABELS pattern)
endif()
