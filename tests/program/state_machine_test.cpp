#include "onlinesurg/program/state_machine.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::program {
namespace {

/// The guided dissection's step order (dissertation Sec. 1.2, Fig. 1.6) as a table.
StateMachine dissection() {
  StateMachine m("idle", "hold");
  for (const char* s :
       {"await_gesture", "follow", "align", "reconstruct", "cut", "paused", "vision_hold", "done"})
    m.add_state(s);
  m.add_transition("idle", Event::kStart, "await_gesture");
  m.add_transition("await_gesture", Event::kGestureRecognised, "follow");
  m.add_transition("follow", Event::kTargetReached, "align");
  m.add_transition("align", Event::kTargetReached, "reconstruct");
  m.add_transition("reconstruct", Event::kTargetReached, "cut");
  m.add_transition("cut", Event::kPedalReleased, "paused");
  m.add_transition("paused", Event::kPedalPressed, "cut");
  m.add_transition("cut", Event::kVisionLost, "vision_hold");
  m.add_transition("vision_hold", Event::kVisionRegained, "cut");
  m.add_transition("cut", Event::kTargetReached, "done");
  m.add_transition("hold", Event::kResume, "idle");
  return m;
}

TEST(StateMachine, RunsTheStepsInOrderAndLogsEveryTransition) {
  StateMachine m = dissection();
  EXPECT_EQ(m.state(), "idle");
  EXPECT_EQ(m.fire(Event::kStart, 0.0), "await_gesture");
  EXPECT_EQ(m.fire(Event::kGestureRejected, 0.5), std::nullopt);  // no command: nothing starts
  EXPECT_EQ(m.state(), "await_gesture");
  EXPECT_EQ(m.fire(Event::kGestureRecognised, 1.0), "follow");
  EXPECT_EQ(m.fire(Event::kTargetReached, 2.0), "align");
  EXPECT_EQ(m.fire(Event::kTargetReached, 3.0), "reconstruct");
  EXPECT_EQ(m.fire(Event::kTargetReached, 4.0), "cut");
  EXPECT_EQ(m.fire(Event::kVisionLost, 5.0), "vision_hold");
  EXPECT_EQ(m.fire(Event::kPedalReleased, 5.5), std::nullopt);  // not declared in vision_hold
  EXPECT_EQ(m.fire(Event::kVisionRegained, 6.0), "cut");
  EXPECT_EQ(m.fire(Event::kPedalReleased, 7.0), "paused");
  EXPECT_EQ(m.fire(Event::kPedalPressed, 8.0), "cut");
  EXPECT_EQ(m.fire(Event::kTargetReached, 9.0), "done");
  EXPECT_EQ(m.ignored_events(), 2U);
  const std::vector<std::string> expected = {"idle>await_gesture@0", "await_gesture>follow@1",
                                             "follow>align@2",       "align>reconstruct@3",
                                             "reconstruct>cut@4",    "cut>vision_hold@5",
                                             "vision_hold>cut@6",    "cut>paused@7",
                                             "paused>cut@8",         "cut>done@9"};
  ASSERT_EQ(m.log().size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const Transition& t = m.log()[i];
    EXPECT_EQ(t.from + ">" + t.to + "@" + std::to_string(static_cast<int>(t.time_s)), expected[i]);
  }
}

TEST(StateMachine, EveryFaultFromEveryStateEntersTheSafeState) {
  for (const Event fault :
       {Event::kDeviceDisconnected, Event::kMeasurementInvalid, Event::kOperatorAbort}) {
    for (const char* state : {"idle", "await_gesture", "follow", "align", "reconstruct", "cut",
                              "paused", "vision_hold", "done"}) {
      StateMachine m = dissection();
      // Walk to `state` along the table.
      const Event path[] = {Event::kStart, Event::kGestureRecognised, Event::kTargetReached,
                            Event::kTargetReached, Event::kTargetReached};
      double t = 0.0;
      for (const Event e : path) {
        if (m.state() == state) break;
        m.fire(e, t += 1.0);
      }
      if (std::string(state) == "paused") m.fire(Event::kPedalReleased, t += 1.0);
      if (std::string(state) == "vision_hold") m.fire(Event::kVisionLost, t += 1.0);
      if (std::string(state) == "done") m.fire(Event::kTargetReached, t += 1.0);
      ASSERT_EQ(m.state(), state);
      EXPECT_EQ(m.fire(fault, t + 1.0), "hold") << state << " " << to_string(fault);
      EXPECT_TRUE(m.in_safe_state());
      EXPECT_EQ(m.log().back().event, fault);
      // A second fault in the safe state changes nothing; only resume leaves it.
      EXPECT_EQ(m.fire(fault, t + 2.0), std::nullopt);
      EXPECT_EQ(m.fire(Event::kStart, t + 3.0), std::nullopt);
      EXPECT_EQ(m.fire(Event::kResume, t + 4.0), "idle");
    }
  }
}

TEST(StateMachine, RefusesMalformedTablesAndTime) {
  StateMachine m("a", "safe");
  m.add_state("b");
  EXPECT_THROW(m.add_state("b"), InvalidArgument);
  EXPECT_THROW(m.add_state(""), InvalidArgument);
  EXPECT_THROW(m.add_transition("a", Event::kStart, "nowhere"), InvalidArgument);
  EXPECT_THROW(m.add_transition("nowhere", Event::kStart, "b"), InvalidArgument);
  m.add_transition("a", Event::kStart, "b");
  EXPECT_THROW(m.add_transition("a", Event::kStart, "safe"), InvalidArgument);
  EXPECT_THROW(StateMachine("", "safe"), InvalidArgument);
  m.fire(Event::kStart, 2.0);
  EXPECT_THROW(m.fire(Event::kResume, 1.0), InvalidArgument);  // time going back
  EXPECT_THROW(m.fire(Event::kResume, std::numeric_limits<double>::quiet_NaN()), InvalidArgument);
  EXPECT_EQ(m.state(), "b");
}

TEST(StateMachine, EventNamesAreUniqueAndOnlyFaultsAreFaults) {
  std::set<std::string> names;
  int faults = 0;
  for (int i = 0; i <= static_cast<int>(Event::kResume); ++i) {
    const auto e = static_cast<Event>(i);
    EXPECT_TRUE(names.insert(std::string(to_string(e))).second) << to_string(e);
    faults += is_fault(e) ? 1 : 0;
  }
  EXPECT_EQ(faults, 3);
  // The enum_name table is in step with the enum: first, last, and past the end.
  EXPECT_EQ(to_string(Event::kStart), "start");
  EXPECT_EQ(to_string(Event::kDeviceDisconnected), "device_disconnected");
  EXPECT_EQ(to_string(Event::kResume), "resume");
  EXPECT_EQ(to_string(static_cast<Event>(static_cast<int>(Event::kResume) + 1)), "unknown");
  EXPECT_EQ(names.size(), 12u);
  EXPECT_FALSE(is_fault(Event::kVisionLost));  // vision loss holds the step, it is no fault
}

}  // namespace
}  // namespace onlinesurg::program
