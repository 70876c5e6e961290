# The `simulate` command end to end (exit codes, --json, outputs, bad input).
if(ONLINESURG_BUILD_TOOLS)
  add_cli_script_test(sim.cli_simulate sim/cli_simulate_test.sh PROPERTIES LABELS sim)
endif()

# The mesh readers are compared with assimp's import, which they replaced (issue 14); assimp is
# a test-only reference, the library does not link it.
find_package(assimp REQUIRED)
target_link_libraries(${target} PRIVATE assimp::assimp)

# The tracker on rendered sequences (rendered_tracking_test.cpp): a test-only use of tracking,
# which the sim library does not depend on.
target_link_libraries(${target} PRIVATE onlinesurg::tracking)
