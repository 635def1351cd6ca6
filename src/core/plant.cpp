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
  for (Vec* x : {&tau_eff, &tau_half, &tau_end, &v2, &v3, &v4, &a1, &a2, &a3, &a4, &dq, &tau_contact})
    x->resize(model.nv);
  for (Vec* x : {&q2, &q3, &q4, &q_next}) x->resize(model.nq);
  normal_torque.resize(model.nv);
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

// computeFrameJacobian(model, data, q, fid, LOCAL_WORLD_ALIGNED, J6) less its first pass: that
// pass recomputes the joint placements of q, which contact()'s forwardKinematics at this q left
// in data; the Jacobian pass is Pinocchio's own, on the same placements
void Plant::contact_jacobian() {
  using JacobianPass = pin::impl::JointJacobianLocalWorldAlignedForwardStep<
      double, 0, pin::JointCollectionDefaultTpl, pin::Data::Matrix6x>;
  const pin::JointIndex joint_id = model.frames[fid].parentJoint;
  const pin::Model::IndexVector& support = model.supports[joint_id];
  pin::SE3& oMframe = data.oMf[fid];
  oMframe = data.oMi[joint_id] * model.frames[fid].placement;
  for (size_t k = 1; k < support.size(); ++k)
    JacobianPass::run(model.joints[support[k]], data.joints[support[k]],
                      JacobianPass::ArgsType(data, oMframe, J6));
}

void Plant::acceleration(const Vec& q, const Vec& v, const Vec& tau, Vec& a, bool kept) {
  if (has_env) {
    double depth, force = kept_force;
    if (!kept) contact(q, v, depth, force);
    if (force > 0.0) {
      J6.setZero();
      contact_jacobian();
      normal_torque.noalias() = local_normal.transpose() * J6.topRows<3>();
      tau_contact = tau + force * normal_torque.transpose();
      a = pin::aba(model, data, q, v, tau_contact);
      return;
    }
  }
  a = pin::aba(model, data, q, v, tau);
}

void Plant::add(const Vec& q, const Vec& d, Vec& out) const {
  if (continuous) pin::integrate(model, q, d, out);
  else out = q + d;
}

void Plant::integrate(Vec& q, Vec& v, const Vec& tau, double t, long substeps, long k) {
  // the loop measured the contact at (q, v) just before: the first stage reuses it
  bool kept = contact_kept;
  contact_kept = false;
  if (euler) {
    for (long i = 0; i < substeps; ++i) {
      dist.apply(tau_eff, tau, t + i * dt, k, i, 0);
      acceleration(q, v, tau_eff, a1, kept && i == 0);
      v = v + dt * a1;
      dq = dt * v;
      add(q, dq, q_next);
      q = q_next;
    }
    contact_kept = false;  // the stages measured other states
    return;
  }
  for (long i = 0; i < substeps; ++i) {
    double ti = t + i * dt;
    dist.apply(tau_eff, tau, ti, k, i, 0);
    dist.apply(tau_half, tau, ti + 0.5 * dt, k, i, 1);
    dist.apply(tau_end, tau, ti + dt, k, i, 2);
    acceleration(q, v, tau_eff, a1, kept && i == 0);
    dq = 0.5 * dt * v;
    add(q, dq, q2);
    v2 = v + 0.5 * dt * a1;
    acceleration(q2, v2, tau_half, a2);
    dq = 0.5 * dt * v2;
    add(q, dq, q3);
    v3 = v + 0.5 * dt * a2;
    acceleration(q3, v3, tau_half, a3);
    dq = dt * v3;
    add(q, dq, q4);
    v4 = v + dt * a3;
    acceleration(q4, v4, tau_end, a4);
    dq = dt / 6.0 * (v + 2 * v2 + 2 * v3 + v4);
    add(q, dq, q_next);
    q = q_next;
    v = v + dt / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4);
  }
  contact_kept = false;  // the stages measured other states
}

double Plant::bare_evaluation(const Vec& q, const Vec& v, const Vec& tau) {
  double sink = 0;
  if (has_env) {  // the contact's calls as acceleration() makes them
    pin::forwardKinematics(model, data, q, v);
    pin::updateFramePlacement(model, data, fid);
    sink += pin::getFrameVelocity(model, data, fid, pin::LOCAL_WORLD_ALIGNED).linear()[0];
    contact_jacobian();
  }
  sink += pin::aba(model, data, q, v, tau)[0];
  return sink;
}

}  // namespace vc
