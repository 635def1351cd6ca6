// The loop of the compiled core: its parts, parameters and record (vicontrol/simulation/
// simulator.py in C++). parse.cpp reads the plain parameters Python hands it
// (vicontrol/simulation/compiled_params.py), loop.cpp runs it, module.cpp binds it.
#pragma once

#include <nanobind/stl/vector.h>

#include <string>
#include <vector>

#include "generators.hpp"

namespace vc {

struct Signal {
  std::string name;
  int width;
  RowMat data;
};

struct Record {
  std::vector<Signal> signals;
  long n;
  int add(const std::string& name, int width) {
    signals.push_back({name, width, RowMat::Constant(n, width, NaN)});
    return int(signals.size()) - 1;
  }
  void put(int i, long k, const Vec& x) { signals[i].data.row(k) = x.transpose(); }
  void put(int i, long k, double x) { signals[i].data(k, 0) = x; }
};

// The sensor's first-order low-pass (sensing.py): the first sample passes, each next one moves
// the output by alpha of its difference to it
struct LowPass {
  bool started = false;
  Eigen::Vector3d y = Eigen::Vector3d::Zero();
  const Eigen::Vector3d& step(const Eigen::Vector3d& x, double alpha) {
    if (!started) { y = x; started = true; }
    else y += alpha * (x - y);
    return y;
  }
};

struct Loop {
  // settings
  long n_steps = 0, substeps = 1;
  double period = 1e-3, dt = 1e-3, divergence_bound = 1, max_force = NaN, max_depth = NaN,
         manipulability_warning = NaN, sing_threshold = 1e-6, sing_max_damping = 1e-4;
  int joint_policy = 0;  // 0 stop, 1 warn, 2 ignore
  bool strict_limits = false;
  // parts
  Plant plant;
  NominalModel nominal;
  Law law;
  bool has_gen = false;
  Generator gen;
  std::vector<Limit> limits;
  Posture posture;
  bool redundant = false;
  std::vector<int> rows, cont_iq, cont_flag;
  Vec q0, v0, lower, upper, force_direction;
  Eigen::Vector3d record_normal = Eigen::Vector3d::Zero();  // the surface's reference normal
  RowMat X_d, Xdot_d, Xddot_d;  // (n_steps, m)
  Vec f_d;                      // (n_steps)
  // rotation task axes: R_d(t) per step, row-major (n_steps, 9); orientation_error as
  // simulator.py records it (|X rotation rows| with all of rx, ry, rz, else |log3(R_d R^T)|)
  bool has_rotation = false, has_orientation = false, full_rotation = false;
  RowMat R_d;
  // a curved surface followed per step: the force direction from the local normal
  bool follow = false;
  // a curved surface not followed: the force direction stays the reference normal's while
  // the plant pushes along the local one (the true force is recorded whole)
  bool curved_fixed = false;
  // sensor
  bool sensor_perfect = true, sensor_filter = false;
  // a sensor at another frame (sensing.frame): the torque is measured about its origin
  bool sensor_elsewhere = false;
  pin::FrameIndex sensor_fid = 0;
  double noise_std = 0, sensor_alpha = 1;
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  RowMat noise;  // (n_steps, 3)
  // the torque channel of measure_wrench (sensing.py): its bias and noise (n_steps, 3)
  double torque_noise_std = 0;
  Eigen::Vector3d torque_bias = Eigen::Vector3d::Zero();
  RowMat torque_noise;

  // parse.cpp
  void parse(const nb::dict& p);
  void parse_environment(const nb::dict& e);
  void parse_disturbance(const nb::dict& dd);
  void parse_sensor(const nb::dict& s);
  void parse_controller(const nb::dict& c);
  void parse_generator(const nb::dict& g);
  // loop.cpp
  void angles_of(const Vec& q, const Vec* previous, Vec& out) const;
  nb::dict run(nb::object progress, long max_steps, nb::object stop_check);
  double floor_seconds(long steps);
};

}  // namespace vc
