# The gesture CLI end to end (hmm score|viterbi|train, gesture synth|train|recognize|eval).
if(TARGET onlinesurg_cli)
  add_cli_script_test(gesture.cli gesture/cli_test.sh PROPERTIES LABELS gesture)
endif()
