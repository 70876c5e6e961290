# The `track` commands end to end (exit codes, --json, outputs, bad input).
if(ONLINESURG_BUILD_TOOLS AND TARGET onlinesurg_cli)
  add_test(NAME tracking.cli_end_to_end
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tracking/cli_test.sh $<TARGET_FILE:onlinesurg_cli>)
  set_tests_properties(tracking.cli_end_to_end PROPERTIES LABELS tracking)
endif()
