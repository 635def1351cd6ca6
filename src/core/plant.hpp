// The true plant: ABA under the held torque, the disturbance and the contact with a plane,
// integrated by RK4 or semi-implicit Euler (vicontrol/simulation/plant.py, step for step).
#pragma once

#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

#include <memory>

#include "params.hpp"

namespace vc {

namespace pin = pinocchio;

// Normal-force laws of vicontrol/environment (duffing.py, linear.py, hunt_crossley.py).
struct ContactLaw {
  enum Kind { DUFFING, LINEAR, HUNT_CROSSLEY } kind = DUFFING;
  double a1 = 0, a2 = 0, k = 0, b = 0, n = 1, lam = 0;
  static double clip(double f) { return f < 0.0 ? 0.0 : f; }
  double force(double depth, double rate) const {
    if (depth <= 0.0) return 0.0;
    switch (kind) {
      case DUFFING: return depth * (a1 + a2 * depth * depth);
      case LINEAR: return clip(k * depth + b * rate);
      default: return clip(std::pow(depth, n) * (k + lam * rate));
    }
  }
};

// tau_d(t) of vicontrol/disturbance.py: closed forms, or values sampled by Python at the
// stage times (index [step][substep][stage]).
struct Disturbance {
  enum Kind { NONE, PAPER, CONSTANT, SINUSOID, SAMPLED } kind = NONE;
  double amplitude = 0, frequency = 0;
  Vec values, amplitudes, frequencies, phases;
  RowMat sampled;  // (n_steps * substeps * 3, nv)
  long substeps = 1;
  // tau - tau_d at time t (stage `stage` of substep `i` of controller step `k`)
  void apply(Vec& tau_eff, const Vec& tau, double t, long k, long i, int stage) const {
    switch (kind) {
      case NONE: tau_eff = tau; return;
      case PAPER: {
        double wt = frequency * t;
        tau_eff = tau;
        tau_eff[0] -= -amplitude * std::cos(wt);
        tau_eff[1] -= amplitude * std::sin(wt);
        return;
      }
      case CONSTANT: tau_eff = tau - values; return;
      case SINUSOID: {
        tau_eff.resize(tau.size());
        for (Eigen::Index j = 0; j < tau.size(); ++j)
          tau_eff[j] = tau[j] - amplitudes[j] * std::sin(frequencies[j] * t + phases[j]);
        return;
      }
      default: tau_eff = tau - sampled.row((k * substeps + i) * 3 + stage).transpose(); return;
    }
  }
};

// The analytic solids of vicontrol/environment/solids.py: signed distance (positive outside)
// and the unit outward normal at the closest surface point.
// a convex mesh through coal (mesh.cpp; coal's headers stay there)
struct MeshDistance;
std::shared_ptr<MeshDistance> make_mesh(const RowMat& vertices, const RowMat& faces,
                                        double gjk_tolerance, double epa_tolerance);
double mesh_distance(MeshDistance& mesh, const Eigen::Vector3d& p, Eigen::Vector3d& n);

struct Solid {
  enum Kind { PLANE, SPHERE, CYLINDER, BOX, MESH } kind = PLANE;
  std::shared_ptr<MeshDistance> mesh;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::UnitZ(),
                  on_axis = Eigen::Vector3d::UnitX(), half = Eigen::Vector3d::Ones();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  double radius = 1, length = NaN;  // NaN: an infinite cylinder
  double distance_and_normal(const Eigen::Vector3d& p, Eigen::Vector3d& n) const {
    if (kind == MESH) return mesh_distance(*mesh, p, n);
    if (kind == SPHERE) {
      Eigen::Vector3d r = p - centre;
      double len = std::sqrt(r.dot(r));
      if (len == 0.0) { n = Eigen::Vector3d::UnitZ(); return -radius; }
      n = r / len;
      return len - radius;
    }
    if (kind == CYLINDER) {
      Eigen::Vector3d r = p - centre;
      double along = r.dot(axis);
      Eigen::Vector3d radial = r - along * axis;
      double rho = std::sqrt(radial.dot(radial));
      Eigen::Vector3d e_rho = rho > 0.0 ? Eigen::Vector3d(radial / rho) : on_axis;
      double d_side = rho - radius;
      if (std::isnan(length)) { n = e_rho; return d_side; }
      Eigen::Vector3d e_cap = along >= 0.0 ? axis : Eigen::Vector3d(-axis);
      double d_cap = std::fabs(along) - 0.5 * length;
      if (d_side > 0.0 && d_cap > 0.0) {
        double dist = std::hypot(d_side, d_cap);
        n = (d_side * e_rho + d_cap * e_cap) / dist;
        return dist;
      }
      if (d_cap > d_side) { n = e_cap; return d_cap; }
      n = e_rho;
      return d_side;
    }
    // BOX
    Eigen::Vector3d local = R.transpose() * (p - centre);
    Eigen::Vector3d q = local.cwiseAbs() - half, sign, outside = q.cwiseMax(0.0);
    for (int i = 0; i < 3; ++i) sign[i] = local[i] >= 0.0 ? 1.0 : -1.0;
    double dist = std::sqrt(outside.dot(outside));
    if (dist > 0.0) { n = R * Eigen::Vector3d(sign.cwiseProduct(outside) / dist); return dist; }
    int ax = 0;
    for (int i = 1; i < 3; ++i) if (q[i] > q[ax]) ax = i;
    Eigen::Vector3d nl = Eigen::Vector3d::Zero();
    nl[ax] = sign[ax];
    n = R * nl;
    return q[ax];
  }
};

struct Plant {
  pin::Model model;
  pin::Data data;
  pin::FrameIndex fid = 0;
  bool has_env = false;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double normal_offset = 0, tool_radius = 0;  // the plane's offset includes the radius
  Solid solid;
  Eigen::Vector3d local_normal = Eigen::Vector3d::Zero();  // of the last contact evaluation
  ContactLaw law;
  Disturbance dist;
  double dt = 1e-3;
  bool euler = false;
  bool continuous = false;  // nq != nv
  pin::Data::Matrix6x J6;
  // work buffers of integrate() and acceleration(), sized by init() and overwritten at every
  // stage, so that a step allocates nothing: the held torque less the disturbance (at the
  // stage's start, half and end time), the stages' states and accelerations, the step added
  // to q, and the torque of the contact force (n^T J_v per newton, then tau plus it)
  Vec tau_eff, tau_half, tau_end;
  Vec q2, q3, q4, q_next, v2, v3, v4, a1, a2, a3, a4, dq;
  Eigen::RowVectorXd normal_torque;
  Vec tau_contact;
  // the last contact() answer, still valid for the state the loop integrates from (the first
  // RK4 or Euler stage asks again for it: simulation/plant.py keeps it the same way)
  bool contact_kept = false;
  double kept_force = 0;

  void init();
  // (depth, force) at (q, v); the force acts along `local_normal` on the robot
  void contact(const Vec& q, const Vec& v, double& depth, double& force);
  // the contact frame's Jacobian (LOCAL_WORLD_ALIGNED) into J6, from the joint placements in
  // data: forwardKinematics must have run at the same q (contact() runs it)
  void contact_jacobian();
  // the joint accelerations; `kept`: the contact at (q, v) is the last contact() answer
  void acceleration(const Vec& q, const Vec& v, const Vec& tau, Vec& a, bool kept = false);
  // q (+) d into out (not q): q + d, or Pinocchio's integrate on continuous joints
  void add(const Vec& q, const Vec& d, Vec& out) const;
  // `substeps` steps of dt from (q, v) at time t with tau held (controller step k)
  void integrate(Vec& q, Vec& v, const Vec& tau, double t, long substeps, long k);
  // the bare Pinocchio calls of one dynamics evaluation (for the floor benchmark)
  double bare_evaluation(const Vec& q, const Vec& v, const Vec& tau);
};

}  // namespace vc
