#pragma once
/// Facade of the robot component: serial-chain kinematics, trocar / RCM geometry, instruments,
/// six-axis arms and their inverse kinematics.
#include "onlinesurg/robot/arm.hpp"
#include "onlinesurg/robot/instrument.hpp"
#include "onlinesurg/robot/serial_chain.hpp"
#include "onlinesurg/robot/trocar.hpp"
