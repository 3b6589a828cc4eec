// A ros2_control-style controller around the generated C ABI, without ROS: the
// control loop a hardware interface runs (read the state interfaces, compute, write the
// command interfaces), with the error handling a robot needs.
//
// The controller is the shipped quadruped's (generated/quadruped, feature `capi`); see
// build.sh for how it is built and linked. Any generated crate works the same way: include
// its header and replace the QUADRUPED_CONTROLLER_ prefix.

#include <array>
#include <cmath>
#include <cstdio>

#include "quadruped_controller.h"

namespace {

constexpr int kP = QUADRUPED_CONTROLLER_P;
constexpr int kU = QUADRUPED_CONTROLLER_U;

enum class ReturnType { kOk, kError };

// What ros2_control's ControllerInterface asks of a controller, reduced to the calls that
// touch the generated code: on_activate() and update().
class HinfController {
 public:
  // Sets the controller at the operating point and the command to the operating torque.
  ReturnType on_activate() {
    if (quadruped_controller_size() != sizeof state_) return ReturnType::kError;
    if (quadruped_controller_init(&state_) != QUADRUPED_CONTROLLER_OK) return ReturnType::kError;
    for (int j = 0; j < kU; ++j) command_[j] = QUADRUPED_CONTROLLER_U0[j];
    return ReturnType::kOk;
  }

  // One control period: `sensors` are the state interfaces in the header's sensor order
  // (physical units), `torques` the command interfaces in its actuator order. On a bad
  // reading the last command is held (the controller state is untouched by the failed
  // step), and the caller decides whether to stop after too many.
  ReturnType update(const std::array<double, kP>& sensors, std::array<double, kU>& torques) {
    const int r = quadruped_controller_step(&state_, sensors.data(), command_.data());
    torques = command_;
    if (r == QUADRUPED_CONTROLLER_OK) {
      bad_readings_ = 0;
      return ReturnType::kOk;
    }
    ++bad_readings_;
    std::fprintf(stderr, "controller: step refused (code %d), holding the last torque\n", r);
    return bad_readings_ > kMaxBadReadings ? ReturnType::kError : ReturnType::kOk;
  }

  // After an emergency stop: back to the operating point before re-engaging.
  void on_deactivate() { quadruped_controller_reset(&state_); }

 private:
  static constexpr int kMaxBadReadings = 3;
  quadruped_controller_t state_{};
  std::array<double, kU> command_{};
  int bad_readings_ = 0;
};

}  // namespace

int main() {
  HinfController controller;
  if (controller.on_activate() != ReturnType::kOk) {
    std::fprintf(stderr, "activation failed: the library does not match the header\n");
    return 1;
  }
  std::array<double, kP> sensors{};
  std::array<double, kU> torques{};
  // The robot standing at its operating point: every torque is the operating torque.
  for (int j = 0; j < kP; ++j) sensors[j] = QUADRUPED_CONTROLLER_Y_OP[j];
  const int cycles = static_cast<int>(QUADRUPED_CONTROLLER_SAMPLE_RATE_HZ);  // one second
  for (int k = 0; k < cycles; ++k) {
    if (controller.update(sensors, torques) != ReturnType::kOk) return 1;
  }
  for (int j = 0; j < kU; ++j) {
    if (torques[j] != QUADRUPED_CONTROLLER_U0[j]) {
      std::fprintf(stderr, "at rest %s got %.17g, expected u0 = %.17g\n",
                   QUADRUPED_CONTROLLER_ACTUATOR_NAMES[j], torques[j], QUADRUPED_CONTROLLER_U0[j]);
      return 1;
    }
  }
  // A tilt of 0.01 rad on the first sensor: the controller answers with a torque.
  sensors[0] += 0.01;
  controller.update(sensors, torques);
  controller.update(sensors, torques);
  double answer = 0.0;
  for (int j = 0; j < kU; ++j) answer += std::fabs(torques[j] - QUADRUPED_CONTROLLER_U0[j]);
  if (!(answer > 0.0)) {
    std::fprintf(stderr, "no torque answered the tilt\n");
    return 1;
  }
  // A dropped reading (NaN): the step is refused, the last torque held.
  const std::array<double, kU> held = torques;
  sensors[kP - 1] = NAN;
  if (controller.update(sensors, torques) != ReturnType::kOk || torques != held) {
    std::fprintf(stderr, "a NaN reading was not handled by holding the torque\n");
    return 1;
  }
  controller.on_deactivate();
  std::printf("C++ update loop: %d cycles at rest gave u0; a 0.01 rad tilt moved the torques by "
              "%.6g N·m in total; a NaN reading held the last torque\n",
              cycles, answer);
  return 0;
}
