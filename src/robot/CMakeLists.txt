onlinesurg_add_component(NAME robot
  SOURCES serial_chain.cpp trocar.cpp
  DEPS core)
