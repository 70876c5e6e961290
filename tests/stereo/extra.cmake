# The simulator makes test data for the pattern GCPs (stereo itself never needs it).
target_link_libraries(onlinesurg_stereo_tests PRIVATE onlinesurg::sim)

# The `stereo` command end to end (single pair with pattern GCPs, batch, bad input).
if(ONLINESURG_BUILD_TOOLS)
  add_test(NAME stereo.cli_stereo
           COMMAND ${CMAKE_COMMAND} -E env ONLINESURG_DATA_DIR=${PROJECT_SOURCE_DIR}/data
                   bash ${CMAKE_CURRENT_SOURCE_DIR}/stereo/cli_stereo_test.sh $<TARGET_FILE:onlinesurg_cli>
                   ${PROJECT_SOURCE_DIR}/data)
  set_tests_properties(stereo.cli_stereo PROPERTIES LABELS stereo)
endif()
