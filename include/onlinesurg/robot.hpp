#pragma once
/// Facade of the robot component: serial-chain kinematics, trocar / RCM geometry, instruments.
#include "onlinesurg/robot/serial_chain.hpp"
#include "onlinesurg/robot/trocar.hpp"
