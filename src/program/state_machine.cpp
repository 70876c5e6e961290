#include "onlinesurg/program/state_machine.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"

namespace onlinesurg::program {

std::string_view to_string(Event event) {
  return enum_name(
      event, {"start", "gesture_recognised", "gesture_rejected", "target_reached", "pedal_pressed",
              "pedal_released", "vision_lost", "vision_regained", "device_disconnected",
              "measurement_invalid", "operator_abort", "resume"});
}

bool is_fault(Event event) {
  return event == Event::kDeviceDisconnected || event == Event::kMeasurementInvalid ||
         event == Event::kOperatorAbort;
}

StateMachine::StateMachine(std::string initial, std::string safe)
    : current_(std::move(initial)), safe_(std::move(safe)) {
  check_argument(!current_.empty() && !safe_.empty(),
                 "StateMachine: state names must not be empty");
  states_.push_back(current_);
  if (safe_ != current_) states_.push_back(safe_);
}

bool StateMachine::has_state(const std::string& name) const {
  return std::find(states_.begin(), states_.end(), name) != states_.end();
}

void StateMachine::add_state(const std::string& name) {
  check_argument(!name.empty(), "StateMachine: state names must not be empty");
  check_argument(!has_state(name), "StateMachine: state '", name, "' declared twice");
  states_.push_back(name);
}

void StateMachine::add_transition(const std::string& from, Event event, const std::string& to) {
  check_argument(has_state(from), "StateMachine: unknown state '", from, "'");
  check_argument(has_state(to), "StateMachine: unknown state '", to, "'");
  const bool taken = std::any_of(edges_.begin(), edges_.end(),
                                 [&](const Edge& e) { return e.from == from && e.event == event; });
  check_argument(!taken, "StateMachine: a second transition from '", from, "' on ",
                 to_string(event));
  edges_.push_back({from, event, to});
}

std::optional<std::string> StateMachine::fire(Event event, double now_s) {
  check_argument(std::isfinite(now_s) && now_s >= last_time_s_,
                 "StateMachine::fire: time must be finite and non-decreasing, got ", now_s);
  last_time_s_ = now_s;
  std::string next;
  const auto edge = std::find_if(edges_.begin(), edges_.end(), [&](const Edge& e) {
    return e.from == current_ && e.event == event;
  });
  if (edge != edges_.end()) {
    next = edge->to;
  } else if (is_fault(event) && current_ != safe_) {
    next = safe_;  // every fault ends in the safe state, declared or not
  } else {
    ++ignored_;
    return std::nullopt;
  }
  log_.push_back({now_s, current_, next, event});
  current_ = next;
  return current_;
}

}  // namespace onlinesurg::program
