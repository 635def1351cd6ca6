// The controller's Pinocchio calls: the nominal terms and the posture's pin::difference (one
// translation unit of its own, compiled in parallel).
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/spatial/explog.hpp>

#include "control.hpp"

namespace vc {

void NominalModel::init() {
  data = pin::Data(model);
  J6 = pin::Data::Matrix6x::Zero(6, model.nv);
  Jd6 = pin::Data::Matrix6x::Zero(6, model.nv);
}
Eigen::Vector3d NominalModel::frame_origin(pin::FrameIndex f) {
  return pin::updateFramePlacement(model, data, f).translation();
}
void NominalModel::compute(const Vec& q, const Vec& v, NominalState& s) {
  const int m = int(rows.size()), nv = model.nv;
  pin::computeMinverse(model, data, q);
  s.Minv = data.Minv;
  s.Minv.triangularView<Eigen::StrictlyLower>() = s.Minv.transpose().triangularView<Eigen::StrictlyLower>();
  s.C = pin::computeCoriolisMatrix(model, data, q, v);
  s.G = pin::computeGeneralizedGravity(model, data, q);
  pin::computeJointJacobiansTimeVariation(model, data, q, v);
  pin::updateFramePlacement(model, data, fid);
  J6.setZero();
  Jd6.setZero();
  pin::getFrameJacobian(model, data, fid, pin::LOCAL_WORLD_ALIGNED, J6);
  pin::getFrameJacobianTimeVariation(model, data, fid, pin::LOCAL_WORLD_ALIGNED, Jd6);
  s.J.resize(m, nv);
  s.Jdot.resize(m, nv);
  s.X.resize(m);
  const auto& p = data.oMf[fid].translation();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  if (has_rotation) {  // log3(R R_ref^T), as rotation_task_position of robot/task_frame.py
    const Eigen::Matrix3d RRt = data.oMf[fid].rotation() * R_ref.transpose();
    r = pin::log3(RRt);
  }
  for (int i = 0; i < m; ++i) {
    s.J.row(i) = J6.row(rows[i]);
    s.Jdot.row(i) = Jd6.row(rows[i]);
    s.X[i] = rows[i] < 3 ? p[rows[i]] : r[rows[i] - 3];
  }
  s.Xdot.noalias() = s.J * v;
}

void Posture::add_torque(const pin::Model& model, Vec& tau0, const Vec& q, const Vec& v,
                         const std::vector<int>& cont_iq, const std::vector<int>& cont_flag) {
  const bool continuous = model.nq != model.nv;
  if (continuous) {
    difference.resize(model.nv);  // Pinocchio writes into a vector of the right size
    pin::difference(model, q, target_q, difference);
    tau0 += stiffness * difference - damping * v;
    joint_angles(q, cont_iq, cont_flag, nullptr, angles);
  } else {
    tau0 += stiffness * (target - q) - damping * v;
  }
  if (band) {  // the push back into the band [lo_edge, hi_edge]
    const Vec& a = continuous ? angles : q;
    tau0 += limit_stiffness * ((lo_edge - a).cwiseMax(0.0) - (a - hi_edge).cwiseMax(0.0));
  }
}

}  // namespace vc
