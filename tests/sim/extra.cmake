# The `simulate` command end to end (exit codes, --json, outputs, bad input).
if(ONLINESURG_BUILD_TOOLS)
  add_test(NAME sim.cli_simulate
           COMMAND ${CMAKE_COMMAND} -E env ONLINESURG_DATA_DIR=${PROJECT_SOURCE_DIR}/data
                   bash ${CMAKE_CURRENT_SOURCE_DIR}/sim/cli_simulate_test.sh $<TARGET_FILE:onlinesurg_cli>
                   ${PROJECT_SOURCE_DIR}/data)
  set_tests_properties(sim.cli_simulate PROPERTIES LABELS sim)
endif()

# The mesh readers are compared with assimp's import, which they replaced (issue 14); assimp is
# a test-only reference, the library does not link it.
find_package(assimp REQUIRED)
target_link_libraries(${target} PRIVATE assimp::assimp)

# The tracker on rendered sequences (rendered_tracking_test.cpp): a test-only use of tracking,
# which the sim library does not depend on.
target_link_libraries(${target} PRIVATE onlinesurg::tracking)
