onlinesurg_add_component(NAME robot
  SOURCES arm.cpp instrument.cpp serial_chain.cpp trocar.cpp
  DEPS core)
