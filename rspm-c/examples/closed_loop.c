/*
 * A seeded closed loop at the scenario's control rate through rspm's C ABI: the
 * scenario's controller on its controller model, the plant its true model integrated by
 * RK4 at the scenario's substeps under the controller's torques and the scenario's
 * disturbance, the measurement the plant's state with seeded uniform noise.
 *
 *   closed_loop SCENARIO.toml CONTROLLER TICKS SEED
 *
 * prints, per tick, the tick, the pose after it [rad] and the torques [N·m] as the bits
 * of each double in hex (so that a comparison is bit for bit). rspm-c/tests/examples.rs
 * runs the same loop through the Rust API and compares.
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rspm.h"

/* Noise amplitudes: 1e-5 rad on the pose, 1e-4 rad/s on the rate. */
#define POSE_NOISE 1e-5
#define RATE_NOISE 1e-4

static int fail(const char *what, rspm_status status) {
  fprintf(stderr, "closed_loop: %s: %s (%s)\n", what, rspm_last_error(),
          rspm_status_name(status));
  return 1;
}

/* splitmix64: the seeded noise, as the Rust side draws it. */
static uint64_t next(uint64_t *state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/* Uniform in [-1, 1). */
static double uniform(uint64_t *state) {
  return (double)(next(state) >> 11) * 0x1.0p-53 * 2.0 - 1.0;
}

static uint64_t bits(double v) {
  uint64_t b;
  memcpy(&b, &v, sizeof b);
  return b;
}

/* dy/dt of the plant's state y = [x, xdot] under the torques tau. */
static rspm_status derivative(const rspm_model *plant, const double y[6], const double tau[3],
                              double dy[6]) {
  rspm_acceleration a;
  rspm_status s = rspm_model_forward_dynamics(plant, y, y + 3, tau, NULL, &a);
  if (s != RSPM_STATUS_OK) return s;
  for (int i = 0; i < 3; i++) {
    dy[i] = y[3 + i];
    dy[3 + i] = a.xddot[i];
  }
  return RSPM_STATUS_OK;
}

/* One classical RK4 step of the plant over dt, torques held. */
static rspm_status rk4(const rspm_model *plant, double y[6], const double tau[3], double dt) {
  double k1[6], k2[6], k3[6], k4[6], stage[6];
  const double half = 0.5 * dt;
  rspm_status s = derivative(plant, y, tau, k1);
  for (int i = 0; i < 6 && s == RSPM_STATUS_OK; i++) stage[i] = y[i] + k1[i] * half;
  if (s == RSPM_STATUS_OK) s = derivative(plant, stage, tau, k2);
  for (int i = 0; i < 6 && s == RSPM_STATUS_OK; i++) stage[i] = y[i] + k2[i] * half;
  if (s == RSPM_STATUS_OK) s = derivative(plant, stage, tau, k3);
  for (int i = 0; i < 6 && s == RSPM_STATUS_OK; i++) stage[i] = y[i] + k3[i] * dt;
  if (s == RSPM_STATUS_OK) s = derivative(plant, stage, tau, k4);
  if (s != RSPM_STATUS_OK) return s;
  for (int i = 0; i < 6; i++) y[i] = y[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * (dt / 6.0);
  return RSPM_STATUS_OK;
}

int main(int argc, char **argv) {
  if (argc != 5) {
    fprintf(stderr, "usage: closed_loop SCENARIO.toml CONTROLLER TICKS SEED\n");
    return 2;
  }
  if (!rspm_abi_compatible()) {
    fprintf(stderr, "closed_loop: librspm does not match rspm.h\n");
    return 1;
  }
  const long ticks = strtol(argv[3], NULL, 10);
  uint64_t noise = strtoull(argv[4], NULL, 10);

  rspm_scenario *scenario = NULL;
  rspm_model *plant = NULL;
  rspm_controller *controller = NULL;
  rspm_status s = rspm_scenario_load(argv[1], &scenario);
  if (s != RSPM_STATUS_OK) return fail("scenario", s);
  rspm_scenario_info info;
  s = rspm_scenario_describe(scenario, &info);
  if (s == RSPM_STATUS_OK) s = rspm_scenario_plant_model(scenario, &plant);
  if (s == RSPM_STATUS_OK) s = rspm_scenario_controller(scenario, argv[2], &controller);
  if (s != RSPM_STATUS_OK) {
    int code = fail("setup", s);
    rspm_scenario_free(scenario);
    rspm_model_free(plant);
    return code;
  }

  double y[6] = {0, 0, 0, 0, 0, 0};
  const double dt = info.period / (double)info.substeps;
  int code = 0;
  for (long k = 0; k < ticks; k++) {
    const double t = (double)k * info.period;
    rspm_measurement measured = {.t = t};
    for (int i = 0; i < 3; i++) {
      measured.x[i] = y[i] + POSE_NOISE * uniform(&noise);
      measured.xdot[i] = y[3 + i] + RATE_NOISE * uniform(&noise);
    }
    rspm_reference reference;
    double tau[3] = {0, 0, 0}, disturbance[3] = {0, 0, 0}, applied[3];
    s = rspm_scenario_reference(scenario, t, &reference);
    if (s == RSPM_STATUS_OK) s = rspm_controller_step(controller, &measured, &reference, tau);
    if (s == RSPM_STATUS_OK) s = rspm_scenario_disturbance(scenario, t, disturbance);
    for (int i = 0; i < 3; i++) applied[i] = tau[i] + disturbance[i];
    for (uint32_t j = 0; j < info.substeps && s == RSPM_STATUS_OK; j++) s = rk4(plant, y, applied, dt);
    if (s != RSPM_STATUS_OK) {
      code = fail("tick", s);
      break;
    }
    printf("%ld", k);
    for (int i = 0; i < 3; i++) printf(" %016" PRIx64, bits(y[i]));
    for (int i = 0; i < 3; i++) printf(" %016" PRIx64, bits(tau[i]));
    printf("\n");
  }
  rspm_controller_free(controller);
  rspm_model_free(plant);
  rspm_scenario_free(scenario);
  return code;
}
