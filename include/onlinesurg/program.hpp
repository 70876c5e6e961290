#pragma once
/// Facade of the program component: surgical programs as state machines whose transitions are
/// events (dissertation Sec. 5.2.4), with a safe state entered on every fault and a transition log.
#include "onlinesurg/program/guided_dissection.hpp"
#include "onlinesurg/program/simulated_run.hpp"
#include "onlinesurg/program/state_machine.hpp"
