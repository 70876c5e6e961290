# The DDS tests see the idlc-generated C types (to write malformed samples and read raw CDR) and
# run on loopback only: CYCLONEDDS_URI names tests/adapters_dds/cyclonedds-loopback.xml (the test
# helper sets the same configuration when the variable is unset, e.g. when run by hand).
target_include_directories(${target} PRIVATE ${PROJECT_BINARY_DIR}/src/adapters/dds)
target_link_libraries(${target} PRIVATE CycloneDDS::ddsc)
add_dependencies(${target} onlinesurg_adapters_dds_idl_generate)
set(extra_test_properties ENVIRONMENT
    "CYCLONEDDS_URI=file://${CMAKE_CURRENT_SOURCE_DIR}/adapters_dds/cyclonedds-loopback.xml")
# Two processes over UDP loopback (the latency benchmark's ping/pong, 2 s): needs the bench build.
if(ONLINESURG_BUILD_BENCH)
  add_test(NAME adapters_dds.two_process
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/adapters_dds/two_process_test.sh
                   $<TARGET_FILE:bench_adapters_dds_latency>)
  set_tests_properties(adapters_dds.two_process PROPERTIES LABELS adapters_dds TIMEOUT 60
    ENVIRONMENT "CYCLONEDDS_URI=file://${CMAKE_CURRENT_SOURCE_DIR}/adapters_dds/cyclonedds-loopback.xml")
  # The streams of the benchmark (JointState 1.5 kHz reliable, stereo Image pairs best effort), 1 s each.
  add_test(NAME adapters_dds.stream
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/adapters_dds/stream_test.sh
                   $<TARGET_FILE:bench_adapters_dds_stream>)
  set_tests_properties(adapters_dds.stream PROPERTIES LABELS adapters_dds TIMEOUT 90
    ENVIRONMENT "CYCLONEDDS_URI=file://${CMAKE_CURRENT_SOURCE_DIR}/adapters_dds/cyclonedds-loopback.xml")
endif()
# The multi-process test (node_robot_test.cpp) runs `onlinesurg node robot`: the CLI is built with
# the tests when the tools are (else that test skips, naming why).
if(TARGET onlinesurg_cli)
  target_compile_definitions(${target} PRIVATE ONLINESURG_TEST_CLI="$<TARGET_FILE:onlinesurg_cli>")
  add_dependencies(${target} onlinesurg_cli)
endif()
# The multi-process tests (node_guide_test.cpp: robot server and guidance node; node_track_test.cpp:
# robot server with its laparoscope, tracking node and guidance node on the tracked tool pose;
# node_stereo_test.cpp: robot server with its stereo laparoscope and the stereo node),
# 10 s each (ONLINESURG_NODE_TEST_SECONDS; the copies gtest_discover_tests finds skip, so the 10 s
# run once). `ctest -L multi_process` finds them. Run alone (RUN_SERIAL): their timing bounds
# (1 kHz, gaps under 50 ms) are about the nodes, not about a machine busy with other tests.
if(TARGET onlinesurg_cli)
  foreach(entry IN ITEMS "multi_process;NodeGuideTest;180" "three_process;NodeTrackTest;240"
                         "stereo_process;NodeStereoTest;300")
    list(GET entry 0 name)
    list(GET entry 1 suite)
    list(GET entry 2 timeout)
    add_test(NAME adapters_dds.${name} COMMAND $<TARGET_FILE:${target}> --gtest_filter=${suite}.*)
    set_tests_properties(adapters_dds.${name} PROPERTIES
      LABELS "adapters_dds;multi_process" TIMEOUT ${timeout} RUN_SERIAL TRUE
      ENVIRONMENT "CYCLONEDDS_URI=file://${CMAKE_CURRENT_SOURCE_DIR}/adapters_dds/cyclonedds-loopback.xml;ONLINESURG_NODE_TEST_SECONDS=10")
  endforeach()
endif()
