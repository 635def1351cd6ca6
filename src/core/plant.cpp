// The plant's Pinocchio calls (one translation unit of its own, compiled in parallel).
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

#include "plant.hpp"

namespace vc {

void Plant::init() {
  data = pin::Data(model);
  J6 = pin::Data::Matrix6x::Zero(6, model.nv);
  continuous = model.nq != model.nv;
}

void Plant::contact(const Vec& q, const Vec& v, double& depth, double& force) {
  depth = 0.0;
  force = 0.0;
  contact_kept = true;
  kept_force = 0.0;
  if (!has_env) return;
  pin::forwardKinematics(model, data, q, v);
  const Eigen::Vector3d p = pin::updateFramePlacement(model, data, fid).translation();
  double signed_distance;
  if (solid.kind == Solid::PLANE) {
    signed_distance = normal.dot(p) - normal_offset;
    local_normal = normal;
  } else {
    signed_distance = solid.distance_and_normal(p, local_normal);
    if (tool_radius != 0.0) signed_distance = signed_distance - tool_radius;  // a ball-ended tip
  }
  if (signed_distance >= 0.0) return;
  Eigen::Vector3d vel = pin::getFrameVelocity(model, data, fid, pin::LOCAL_WORLD_ALIGNED).linear();
  depth = -signed_distance;
  force = law.force(depth, -local_normal.dot(vel));
  kept_force = force;
}

void Plant::acceleration(const Vec& q, const Vec& v, const Vec& tau, Vec& a, bool kept) {
  if (has_env) {
    double depth, force = kept_force;
    if (!kept) contact(q, v, depth, force);
    if (force > 0.0) {
      J6.setZero();
      pin::computeFrameJacobian(model, data, q, fid, pin::LOCAL_WORLD_ALIGNED, J6);
      Vec t2 = tau + force * (local_normal.transpose() * J6.topRows<3>()).transpose();
      a = pin::aba(model, data, q, v, t2);
      return;
    }
  }
  a = pin::aba(model, data, q, v, tau);
}

void Plant::add(const Vec& q, const Vec& d, Vec& out) const {
  if (continuous) out = pin::integrate(model, q, d);
  else out = q + d;
}

void Plant::integrate(Vec& q, Vec& v, const Vec& tau, double t, long substeps, long k) {
  Vec a1, a2, a3, a4, q2, q3, q4, v2, v3, v4, tau_h, tau1, qn;
  // the loop measured the contact at (q, v) just before: the first stage reuses it
  bool kept = contact_kept;
  contact_kept = false;
  if (euler) {
    for (long i = 0; i < substeps; ++i) {
      dist.apply(tau_eff, tau, t + i * dt, k, i, 0);
      acceleration(q, v, tau_eff, a1, kept && i == 0);
      v = v + dt * a1;
      add(q, dt * v, qn);
      q = qn;
    }
    contact_kept = false;  // the stages measured other states
    return;
  }
  for (long i = 0; i < substeps; ++i) {
    double ti = t + i * dt;
    dist.apply(tau_eff, tau, ti, k, i, 0);
    dist.apply(tau_h, tau, ti + 0.5 * dt, k, i, 1);
    dist.apply(tau1, tau, ti + dt, k, i, 2);
    acceleration(q, v, tau_eff, a1, kept && i == 0);
    add(q, 0.5 * dt * v, q2);
    v2 = v + 0.5 * dt * a1;
    acceleration(q2, v2, tau_h, a2);
    add(q, 0.5 * dt * v2, q3);
    v3 = v + 0.5 * dt * a2;
    acceleration(q3, v3, tau_h, a3);
    add(q, dt * v3, q4);
    v4 = v + dt * a3;
    acceleration(q4, v4, tau1, a4);
    add(q, dt / 6.0 * (v + 2 * v2 + 2 * v3 + v4), qn);
    q = qn;
    v = v + dt / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4);
  }
  contact_kept = false;  // the stages measured other states
}

double Plant::bare_evaluation(const Vec& q, const Vec& v, const Vec& tau) {
double sink = 0;
if (has_env) {
  pin::forwardKinematics(model, data, q, v);
  pin::updateFramePlacement(model, data, fid);
  sink += pin::getFrameVelocity(model, data, fid, pin::LOCAL_WORLD_ALIGNED).linear()[0];
  pin::computeFrameJacobian(model, data, q, fid, pin::LOCAL_WORLD_ALIGNED, J6);
}
  sink += pin::aba(model, data, q, v, tau)[0];
  return sink;
}

}  // namespace vc
