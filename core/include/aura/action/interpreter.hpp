// aura/action/interpreter.hpp -- steps a parsed Program on a RobotBackend.
//
// Time: the interpreter has no clock. advance_to(now_ns) runs the program and the backend
// forward in whole control periods up to host time `now_ns`: each period it finishes the
// current instruction if the backend reports it done, starts the following ones (zero-time
// instructions -- set_speed, compliant, branches -- all run in the same period), then lets
// the backend integrate one period. With the twin this makes a run a pure function of the
// program, the positions and the sequence of advance_to() times.
//
// Control: pause() (the arm decelerates and holds; waits freeze), resume(), stop() (ends the
// run, state stopped), safety_interrupt(reason) (halts the arm at once, state interrupted).
// stop and safety_interrupt act on the backend immediately, so the arm is at rest at the
// next control period whether it was moving or between motions.
//
// Every motion and gripper command has a timeout derived from its length and speed
// (motion_bounds.hpp); one that runs out stops the backend and fails the run.
//
// compliant(on) turns force mode on; every motion turns it off before it starts and back on
// when it ends. Every instruction that ran is recorded as a ProgramEvent.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "aura/action/motion_bounds.hpp"
#include "aura/action/named_positions.hpp"
#include "aura/action/program.hpp"
#include "aura/action/robot_backend.hpp"

namespace aura::action {

enum class RunState { running, paused, succeeded, failed, stopped, interrupted };
const char* to_string(RunState state);
inline bool is_terminal(RunState s) { return s != RunState::running && s != RunState::paused; }

struct ProgramEvent {
  std::string program;      // program the instruction is written in
  std::string file;
  int line = 0;
  std::string instruction;  // text after parameter substitution
  double start_s = 0.0;     // host time, seconds
  double end_s = 0.0;
  std::string result;       // "ok", "true"/"false" (conditions), or why it failed
  std::vector<Joints> path; // a planned joint move: its waypoints, start first; else empty
};

// What a joint-space move runs (motion_guard.hpp makes these): the waypoints after the
// current joints (the target alone for a direct move, a planned path otherwise), or an
// error that fails the step before the arm moves.
struct JointMove {
  std::vector<Joints> waypoints;
  std::vector<Joints> planned_path;  // set when planned: the whole path, start first
  double planning_time_s = 0.0;      // planning and shortcutting, when planned
  std::string error;
};
// Called before each joint-space move (movej, movetojoint, moverelative) with the step, the
// current joints, the target and the instruction's plan= argument (unset: not given).
using JointMoveGuard =
    std::function<JointMove(const Step& step, const Joints& from, const Joints& to, std::optional<bool> plan)>;

struct InterpreterOptions {
  double speed_scale = 1.0;  // multiplies every set_speed
  JointLimits limits = JointLimits::ur5();
  double gripper_closed_threshold = 0.5;  // gripper_closed <=> closure > threshold
  JointMoveGuard joint_move;  // unset: every joint move goes straight to its target
  // Every motion's timeout (motion_bounds.hpp): planned duration x factor + margin.
  MotionTimeout motion_timeout;
};

class Interpreter {
 public:
  Interpreter(Program program, RobotBackend& backend, const NamedPositions& positions,
              InterpreterOptions options = {});

  void advance_to(std::int64_t now_ns);
  void pause();
  void resume();
  void stop();
  void safety_interrupt(const std::string& reason);

  RunState state() const { return state_; }
  double progress() const;
  const std::string& message() const { return message_; }  // failure reason, or ""
  const Step* current_step() const;
  const Program& program() const { return program_; }
  const std::vector<ProgramEvent>& events() const { return events_; }
  // Called with each event as it is recorded.
  void set_event_sink(std::function<void(const ProgramEvent&)> sink) { sink_ = std::move(sink); }

 private:
  void process();
  bool finish_current();  // true when the current step is done (or was instantaneous)
  void begin(std::size_t index);
  void record(const Step& step, double start_s, std::string result);
  void fail(const std::string& why);
  bool evaluate(const Condition& c) const;
  // Issues a joint move through options_.joint_move; false when the step failed.
  bool start_joint_move(const Step& step, const Joints& target, std::optional<bool> plan, double speed);
  CommandId first_waypoint(const Joints& target, double speed);  // issues the move's first leg
  std::optional<Joints> joints_of(const std::string& name) const;
  double now_s() const;

  Program program_;
  RobotBackend& backend_;
  const NamedPositions& positions_;
  InterpreterOptions options_;
  RunState state_ = RunState::running;
  std::string message_;
  std::size_t pc_ = 0;
  bool step_active_ = false;
  double step_start_s_ = 0.0;
  std::optional<CommandId> command_;
  bool restore_compliant_ = false;
  std::int64_t wait_left_ns_ = 0;
  MotionDeadline deadline_;  // of the running motion or gripper command
  double speed_ = 1.0;
  std::vector<Joints> waypoints_left_;  // of the current joint move, after the one running
  std::vector<Joints> step_path_;       // the current step's planned path (for its event)
  double move_speed_ = 1.0;
  bool compliant_ = false;
  std::vector<std::pair<std::size_t, double>> open_calls_;  // EnterCall index, start
  std::vector<ProgramEvent> events_;
  std::function<void(const ProgramEvent&)> sink_;
};

}  // namespace aura::action
