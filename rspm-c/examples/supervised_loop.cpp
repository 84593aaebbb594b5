// A seeded, supervised closed loop through rspm.hpp: the scenario's controller behind the
// safety supervisor of a patient profile, the plant integrated by RK4 at the scenario's
// substeps, the measurement the plant's state with seeded uniform noise (as
// closed_loop.c's).
//
//   supervised_loop SCENARIO.toml CONTROLLER PROFILE.toml TICKS SEED
//
// prints, per tick, the tick, the pose after it [rad] and the torques sent [N·m] as the
// bits of each double in hex, then the supervisor's state and fault codes.
// rspm-c/tests/examples.rs runs the same loop through the Rust API and compares.
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "rspm.h"  // twice, through rspm.hpp too: the header guards itself
#include "rspm.hpp"

namespace {

constexpr double kPoseNoise = 1e-5;  // [rad]
constexpr double kRateNoise = 1e-4;  // [rad/s]

// splitmix64, as closed_loop.c's.
struct Noise {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53 * 2.0 - 1.0; }
};

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

using State = std::array<double, 6>;

State derivative(const rspm::Model &plant, const State &y, const rspm::Vec3 &tau) {
  const rspm_acceleration a = plant.forward_dynamics({y[0], y[1], y[2]}, {y[3], y[4], y[5]}, tau);
  return {y[3], y[4], y[5], a.xddot[0], a.xddot[1], a.xddot[2]};
}

// One classical RK4 step over dt, torques held.
void rk4(const rspm::Model &plant, State &y, const rspm::Vec3 &tau, double dt) {
  const double half = 0.5 * dt;
  State stage;
  const State k1 = derivative(plant, y, tau);
  for (int i = 0; i < 6; i++) stage[i] = y[i] + k1[i] * half;
  const State k2 = derivative(plant, stage, tau);
  for (int i = 0; i < 6; i++) stage[i] = y[i] + k2[i] * half;
  const State k3 = derivative(plant, stage, tau);
  for (int i = 0; i < 6; i++) stage[i] = y[i] + k3[i] * dt;
  const State k4 = derivative(plant, stage, tau);
  for (int i = 0; i < 6; i++) y[i] = y[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * (dt / 6.0);
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: supervised_loop SCENARIO.toml CONTROLLER PROFILE.toml TICKS SEED\n");
    return 2;
  }
  try {
    rspm::require_compatible_abi();
    const rspm::Scenario scenario(argv[1]);
    const rspm_scenario_info info = scenario.info();
    const rspm::Model plant = scenario.plant_model();
    rspm::Controller controller = scenario.controller(argv[2]);
    rspm::Supervisor supervisor = rspm::Supervisor::load(argv[3], info.period);
    const long ticks = std::stol(argv[4]);
    Noise noise{std::stoull(argv[5])};

    State y{};
    const double dt = info.period / static_cast<double>(info.substeps);
    for (long k = 0; k < ticks; k++) {
      const double t = static_cast<double>(k) * info.period;
      rspm_measurement measured{};
      measured.t = t;
      for (int i = 0; i < 3; i++) {
        measured.x[i] = y[i] + kPoseNoise * noise.uniform();
        measured.xdot[i] = y[3 + i] + kRateNoise * noise.uniform();
      }
      const rspm_decision decision = supervisor.tick(controller, measured, scenario.reference(t));
      const rspm::Vec3 disturbance = scenario.disturbance(t);
      const rspm::Vec3 applied{decision.tau[0] + disturbance[0], decision.tau[1] + disturbance[1],
                               decision.tau[2] + disturbance[2]};
      for (std::uint32_t j = 0; j < info.substeps; j++) rk4(plant, y, applied, dt);
      std::printf("%ld", k);
      for (int i = 0; i < 3; i++) std::printf(" %016" PRIx64, bits(y[i]));
      for (int i = 0; i < 3; i++) std::printf(" %016" PRIx64, bits(decision.tau[i]));
      std::printf(" %d %d\n", static_cast<int>(decision.state), static_cast<int>(decision.fault));
    }
  } catch (const std::exception &e) {
    std::fprintf(stderr, "supervised_loop: %s\n", e.what());
    return 1;
  }
  return 0;
}
