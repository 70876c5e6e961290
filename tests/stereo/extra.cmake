# The simulator makes test data for the pattern GCPs (stereo itself never needs it).
target_link_libraries(onlinesurg_stereo_tests PRIVATE onlinesurg::sim)

# The `stereo` command end to end (single pair with pattern GCPs, batch, bad input).
if(ONLINESURG_BUILD_TOOLS)
  # AddressSanitizer's quarantine keeps freed memory, so peak RSS says nothing there.
  set(stereo_cli_sanitized 0)
  if(CMAKE_CXX_FLAGS MATCHES "fsanitize=address")
    set(stereo_cli_sanitized 1)
  endif()
  add_test(NAME stereo.cli_stereo
           COMMAND ${CMAKE_COMMAND} -E env ONLINESURG_DATA_DIR=${PROJECT_SOURCE_DIR}/data
                   ONLINESURG_SANITIZED=${stereo_cli_sanitized}
                   bash ${CMAKE_CURRENT_SOURCE_DIR}/stereo/cli_stereo_test.sh $<TARGET_FILE:onlinesurg_cli>
                   ${PROJECT_SOURCE_DIR}/data)
  set_tests_properties(stereo.cli_stereo PROPERTIES LABELS stereo)
endif()
