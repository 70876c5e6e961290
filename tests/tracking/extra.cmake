# The `track` commands end to end (exit codes, --json, outputs, bad input).
if(ONLINESURG_BUILD_TOOLS AND TARGET onlinesurg_cli)
  add_cli_script_test(tracking.cli_end_to_end tracking/cli_test.sh PROPERTIES LABELS tracking)
endif()
