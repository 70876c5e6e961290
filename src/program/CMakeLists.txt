# Surgical programs: state machines over the components' steps (dissertation Sec. 5.2.4).
onlinesurg_add_component(NAME program
  SOURCES state_machine.cpp
  DEPS core)
