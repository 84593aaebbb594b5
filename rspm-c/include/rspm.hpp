// rspm.hpp: C++17 RAII wrappers over rspm.h.
//
// Each handle owns its C object and frees it once (movable, not copyable). A call that
// fails throws rspm::Error with the status and rspm_last_error()'s message; the per-tick
// calls (Model::terms, Controller::step, Observer::estimate and advance, Supervisor::tick
// and step) allocate nothing on success. docs/c-api.md is the guide.
#ifndef RSPM_HPP
#define RSPM_HPP

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "rspm.h"

namespace rspm {

using Vec3 = std::array<double, 3>;

// A failed call: the status and what rspm_last_error() said.
class Error : public std::runtime_error {
 public:
  Error(rspm_status status, const std::string &what) : std::runtime_error(what), status_(status) {}
  rspm_status status() const noexcept { return status_; }

 private:
  rspm_status status_;
};

namespace detail {
// A C string that may be null, as a std::string.
inline std::string text(const char *s) { return s ? std::string(s) : std::string(); }

inline void check(rspm_status status) {
  if (status != RSPM_STATUS_OK) {
    throw Error(status, std::string(rspm_status_name(status)) + ": " + rspm_last_error());
  }
}

template <typename T, void (*Free)(T *)>
struct Deleter {
  void operator()(T *p) const noexcept { Free(p); }
};

template <typename T, void (*Free)(T *)>
using Owned = std::unique_ptr<T, Deleter<T, Free>>;

template <typename T, void (*Free)(T *), typename Make>
Owned<T, Free> make(Make make) {
  T *raw = nullptr;
  check(make(&raw));
  return Owned<T, Free>(raw);
}
}  // namespace detail

// Throws unless the library linked is the one rspm.h describes.
inline void require_compatible_abi() {
  if (!rspm_abi_compatible()) {
    throw Error(RSPM_STATUS_INVALID_ARGUMENT, "librspm does not match rspm.h (ABI version or struct sizes)");
  }
}

// A robot's model: immutable, shareable between threads.
class Model {
 public:
  static Model builtin() {
    return Model(detail::make<rspm_model, rspm_model_free>([](rspm_model **out) { return rspm_model_builtin(out); }));
  }
  static Model load(const std::string &path) {
    return Model(detail::make<rspm_model, rspm_model_free>(
        [&](rspm_model **out) { return rspm_model_load(path.c_str(), out); }));
  }

  std::string name() const { return detail::text(rspm_model_name(get())); }
  rspm_kinematics kinematics(const Vec3 &x) const {
    rspm_kinematics k;
    detail::check(rspm_model_kinematics(get(), x.data(), &k));
    return k;
  }
  Vec3 forward_kinematics(const Vec3 &theta, const Vec3 &guess = {0, 0, 0}) const {
    Vec3 x;
    detail::check(rspm_model_forward_kinematics(get(), theta.data(), guess.data(), x.data()));
    return x;
  }
  rspm_dynamics dynamics(const Vec3 &x, const Vec3 &xdot) const {
    rspm_dynamics d;
    detail::check(rspm_model_dynamics(get(), x.data(), xdot.data(), &d));
    return d;
  }
  rspm_terms terms(const Vec3 &x, const Vec3 &xdot) const {
    rspm_terms t;
    detail::check(rspm_model_terms(get(), x.data(), xdot.data(), &t));
    return t;
  }
  rspm_acceleration forward_dynamics(const Vec3 &x, const Vec3 &xdot, const Vec3 &tau,
                                     const Vec3 &moment = {0, 0, 0}) const {
    rspm_acceleration a;
    detail::check(rspm_model_forward_dynamics(get(), x.data(), xdot.data(), tau.data(), moment.data(), &a));
    return a;
  }
  rspm_gains default_gains(double period) const {
    rspm_gains g;
    detail::check(rspm_gains_default(get(), period, &g));
    return g;
  }

  const rspm_model *get() const noexcept { return owned_ ? owned_.get() : borrowed_; }

 private:
  friend class Controller;
  friend class Scenario;
  explicit Model(detail::Owned<rspm_model, rspm_model_free> m) : owned_(std::move(m)) {}
  explicit Model(const rspm_model *borrowed) : borrowed_(borrowed) {}
  detail::Owned<rspm_model, rspm_model_free> owned_;
  const rspm_model *borrowed_ = nullptr;
};

// A controller with its own model; one thread at a time.
class Controller {
 public:
  // `name` on a copy of `model` with `gains` (and the LPM and observer gain for the
  // ankle-compensating controllers).
  static Controller make(const Model &model, const std::string &name, const rspm_gains &gains,
                         const rspm_lpm *lpm = nullptr, double observer_gain = 0.0) {
    return Controller(detail::make<rspm_controller, rspm_controller_free>([&](rspm_controller **out) {
      return rspm_controller_new(model.get(), name.c_str(), &gains, lpm, observer_gain, out);
    }));
  }

  std::string name() const { return detail::text(rspm_controller_name(get())); }
  // The controller's own model, borrowed: valid while this controller lives (so not of a
  // temporary controller).
  Model model() const & { return Model(rspm_controller_model(get())); }
  Model model() const && = delete;
  void reset() { detail::check(rspm_controller_reset(get())); }
  Vec3 step(const rspm_measurement &measured, const rspm_reference &reference) {
    Vec3 tau;
    detail::check(rspm_controller_step(get(), &measured, &reference, tau.data()));
    return tau;
  }
  Vec3 step(const rspm_measurement &measured, const rspm_reference &reference, const rspm_terms &terms) {
    Vec3 tau;
    detail::check(rspm_controller_step_terms(get(), &measured, &reference, &terms, tau.data()));
    return tau;
  }
  rspm_terms terms() const {
    rspm_terms t;
    detail::check(rspm_controller_terms(get(), &t));
    return t;
  }

  rspm_controller *get() const noexcept { return c_.get(); }

 private:
  friend class Scenario;
  explicit Controller(detail::Owned<rspm_controller, rspm_controller_free> c) : c_(std::move(c)) {}
  detail::Owned<rspm_controller, rspm_controller_free> c_;
};

// The momentum observer; one thread at a time.
class Observer {
 public:
  Observer(const Vec3 &gain, double period)
      : o_(detail::make<rspm_observer, rspm_observer_free>(
            [&](rspm_observer **out) { return rspm_observer_new(gain.data(), period, out); })) {}

  Vec3 estimate(const rspm_terms &terms, const Vec3 &xdot) {
    Vec3 r;
    detail::check(rspm_observer_estimate(o_.get(), &terms, xdot.data(), r.data()));
    return r;
  }
  void advance(const rspm_terms &terms, const Vec3 &tau_known) {
    detail::check(rspm_observer_advance(o_.get(), &terms, tau_known.data()));
  }
  void reset() { detail::check(rspm_observer_reset(o_.get())); }

 private:
  detail::Owned<rspm_observer, rspm_observer_free> o_;
};

// The safety supervisor between a controller and the motors; one thread at a time.
class Supervisor {
 public:
  static Supervisor load(const std::string &profile_path, double period) {
    return Supervisor(detail::make<rspm_supervisor, rspm_supervisor_free>(
        [&](rspm_supervisor **out) { return rspm_supervisor_load(profile_path.c_str(), period, out); }));
  }

  rspm_decision tick(Controller &controller, const rspm_measurement &measured, const rspm_reference &reference) {
    rspm_decision d;
    detail::check(rspm_supervisor_tick(get(), controller.get(), &measured, &reference, &d));
    return d;
  }
  rspm_decision step(const Model &model, const rspm_measurement &measured, const Vec3 &tau) {
    rspm_decision d;
    detail::check(rspm_supervisor_step(get(), model.get(), &measured, tau.data(), &d));
    return d;
  }
  void reset(const rspm_measurement &measured) { detail::check(rspm_supervisor_reset(get(), &measured)); }
  rspm_state state() const {
    std::int32_t s = RSPM_STATE_RUNNING;
    detail::check(rspm_supervisor_state(get(), &s));
    return static_cast<rspm_state>(s);
  }
  // The fault that stopped it (RSPM_FAULT_NONE if none), when [s], and what happened (the
  // first 1023 bytes).
  struct Cause {
    rspm_fault kind;
    double t;
    std::string message;
  };
  Cause cause() const {
    std::int32_t kind = RSPM_FAULT_NONE;
    Cause c{RSPM_FAULT_NONE, 0.0, std::string(1024, '\0')};
    detail::check(rspm_supervisor_cause(get(), &kind, &c.t, c.message.data(), c.message.size()));
    c.kind = static_cast<rspm_fault>(kind);
    c.message.resize(c.message.find('\0'));
    return c;
  }

  rspm_supervisor *get() const noexcept { return s_.get(); }

 private:
  friend class Scenario;
  explicit Supervisor(detail::Owned<rspm_supervisor, rspm_supervisor_free> s) : s_(std::move(s)) {}
  detail::Owned<rspm_supervisor, rspm_supervisor_free> s_;
};

// A validated scenario file: immutable, shareable between threads.
class Scenario {
 public:
  explicit Scenario(const std::string &path)
      : s_(detail::make<rspm_scenario, rspm_scenario_free>(
            [&](rspm_scenario **out) { return rspm_scenario_load(path.c_str(), out); })) {}

  rspm_scenario_info info() const {
    rspm_scenario_info i;
    detail::check(rspm_scenario_describe(s_.get(), &i));
    return i;
  }
  rspm_reference reference(double t) const {
    rspm_reference r;
    detail::check(rspm_scenario_reference(s_.get(), t, &r));
    return r;
  }
  Vec3 disturbance(double t) const {
    Vec3 tau;
    detail::check(rspm_scenario_disturbance(s_.get(), t, tau.data()));
    return tau;
  }
  Controller controller(const std::string &name) const {
    return Controller(detail::make<rspm_controller, rspm_controller_free>(
        [&](rspm_controller **out) { return rspm_scenario_controller(s_.get(), name.c_str(), out); }));
  }
  Model plant_model() const {
    return Model(detail::make<rspm_model, rspm_model_free>(
        [&](rspm_model **out) { return rspm_scenario_plant_model(s_.get(), out); }));
  }
  Supervisor supervisor() const {
    return Supervisor(detail::make<rspm_supervisor, rspm_supervisor_free>(
        [&](rspm_supervisor **out) { return rspm_scenario_supervisor(s_.get(), out); }));
  }

 private:
  detail::Owned<rspm_scenario, rspm_scenario_free> s_;
};

}  // namespace rspm

#endif  // RSPM_HPP
