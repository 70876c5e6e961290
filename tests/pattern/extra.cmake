# The `pattern` commands end to end (exit codes, --json, outputs, inputs never overwritten).
if(ONLINESURG_BUILD_TOOLS)
  add_cli_script_test(pattern.cli_pattern pattern/cli_pattern_test.sh PROPERTIES LABELS pattern)
endif()
