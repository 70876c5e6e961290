# The simulator makes test data for the pattern GCPs (stereo itself never needs it).
target_link_libraries(onlinesurg_stereo_tests PRIVATE onlinesurg::sim)

# The `stereo` command end to end (single pair with pattern GCPs, batch, bad input).
if(ONLINESURG_BUILD_TOOLS)
  # AddressSanitizer's quarantine keeps freed memory, so peak RSS says nothing there.
  set(stereo_cli_sanitized 0)
  if(CMAKE_CXX_FLAGS MATCHES "fsanitize=address")
    set(stereo_cli_sanitized 1)
  endif()
  add_cli_script_test(stereo.cli_stereo stereo/cli_stereo_test.sh
                      ENV ONLINESURG_SANITIZED=${stereo_cli_sanitized} PROPERTIES LABELS stereo)
endif()
