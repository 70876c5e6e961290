#pragma once
/// Surgical programs as state machines whose transitions are events (dissertation Sec. 5.2.4:
/// the main module runs a "surgical program", each step a state, gestures, pedals and the
/// vision and device layers the events). The machine is data: named states, a transition table,
/// a safe state entered on every fault, and a timestamped log of every transition, so a run can
/// be asserted and replayed.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace onlinesurg::program {

/// What happens to a surgical program. Faults (is_fault) lead to the safe state from any state.
enum class Event {
  kStart,               ///< the operator starts the program
  kGestureRecognised,   ///< a command gesture was recognised (gesture::Recognizer accepted it)
  kGestureRejected,     ///< a manipulation was classified as no command (null model won)
  kTargetReached,       ///< the current step's goal is met (servo converged, cut finished, ...)
  kPedalPressed,        ///< the operator's dead-man pedal is down: motion allowed
  kPedalReleased,       ///< the pedal is up: no motion
  kVisionLost,          ///< the tracker or the stereo reconstruction lost the scene
  kVisionRegained,      ///< vision is back after kVisionLost
  kDeviceDisconnected,  ///< a device stopped answering (adapters' status "disconnected")
  kMeasurementInvalid,  ///< a measurement held NaN or an impossible value
  kOperatorAbort,       ///< the operator aborts
  kResume,              ///< the operator resumes after a fault was cleared
};

/// Human-readable name of an event ("vision_lost"); used in logs and reports.
[[nodiscard]] std::string_view to_string(Event event);
/// Device disconnection, invalid measurement and abort: the program must enter its safe state.
[[nodiscard]] bool is_fault(Event event);

/// One entry of the transition log.
struct Transition {
  double time_s = 0.0;  ///< the program's clock when the event arrived
  std::string from;
  std::string to;
  Event event = Event::kStart;
};

/// A finite state machine with a safe state: transitions are declared once, fire() applies one
/// event, and every fault event from any state (including ones without a declared transition)
/// enters the safe state. Events without a transition from the current state are ignored and
/// counted, never an error: a pedal released while idle changes nothing.
class StateMachine {
 public:
  /// `initial` is the state before the first event; `safe` the state of every fault (hold the
  /// instrument, zero force). Both are added as states. Throws InvalidArgument on empty names.
  StateMachine(std::string initial, std::string safe);

  /// Declares a state (names are unique; adding one twice is an InvalidArgument).
  void add_state(const std::string& name);
  /// Declares `from` --event--> `to`; both must be states; one transition per (from, event).
  void add_transition(const std::string& from, Event event, const std::string& to);

  /// Applies `event` at time `now_s` (non-decreasing; an earlier time is an InvalidArgument);
  /// returns the new state when a transition happened, nothing when the event was ignored.
  std::optional<std::string> fire(Event event, double now_s);

  [[nodiscard]] const std::string& state() const { return current_; }
  [[nodiscard]] const std::string& safe_state() const { return safe_; }
  [[nodiscard]] bool in_safe_state() const { return current_ == safe_; }
  [[nodiscard]] const std::vector<Transition>& log() const { return log_; }
  /// Events that had no transition from the state they arrived in.
  [[nodiscard]] std::size_t ignored_events() const { return ignored_; }
  [[nodiscard]] bool has_state(const std::string& name) const;

 private:
  struct Edge {
    std::string from;
    Event event;
    std::string to;
  };
  std::vector<std::string> states_;
  std::vector<Edge> edges_;
  std::string current_;
  std::string safe_;
  std::vector<Transition> log_;
  std::size_t ignored_ = 0;
  double last_time_s_ = -1e300;
};

}  // namespace onlinesurg::program
