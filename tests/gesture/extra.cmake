# The gesture CLI end to end (hmm score|viterbi|train, gesture synth|train|recognize|eval).
if(TARGET onlinesurg_cli)
  add_test(NAME gesture.cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gesture/cli_test.sh $<TARGET_FILE:onlinesurg_cli>)
  set_tests_properties(gesture.cli PROPERTIES LABELS gesture)
endif()
