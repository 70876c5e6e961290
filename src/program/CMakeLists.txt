# Surgical programs: state machines over the components' steps (dissertation Sec. 5.2.4), run on
# the adapters' device interfaces (so this component comes after src/adapters).
onlinesurg_add_component(NAME program
  SOURCES state_machine.cpp guided_dissection.cpp simulated_run.cpp program_file.cpp
  DEPS adapters experiment tracking sim control gesture robot pattern io core)
