// The controller: nominal-model terms, task-space dynamics with the damped inverse, the task
// laws (FBAVIC/FBIC with their FLS and adaptive law, impedance), the null-space posture and
// the torque limits (vicontrol/robot/model.py, task_dynamics.py, vicontrol/controllers,
// vicontrol/fuzzy), step for step.
#pragma once

#include <vector>

#include "plant.hpp"

namespace vc {

// What a task law sees: the nominal terms at the measured (q, v), task rows only.
struct NominalState {
  Vec G, X, Xdot;
  Mat Minv, C, J, Jdot;
};

struct TaskDynamics {
  Mat M_x, C_x, J_bar;
  Vec G_x;
  double manipulability = 0, damping = 0;
  // task_dynamics()'s work, kept from step to step so that the same sizes allocate nothing:
  // M^-1 J^T, A = J M^-1 J^T (and its symmetric part), A + d I and its inverse, J_bar^T C,
  // M_x Jdot, J J^T; the eigenvalue solver and the LU (of A + d I, then of J J^T)
  Mat Minv_JT, A, A_sym, A_damped, A_inv, JbarT_C, Mx_Jdot, JJ;
  Eigen::SelfAdjointEigenSolver<Mat> eigen;
  Eigen::PartialPivLU<Mat> lu;
};

struct NominalModel {
  pin::Model model;
  pin::Data data;
  pin::FrameIndex fid = 0;
  std::vector<int> rows;
  // the orientation reference R_ref of the rotation rows (rows 3-5): X there is log3(R R_ref^T)
  bool has_rotation = false;
  Eigen::Matrix3d R_ref = Eigen::Matrix3d::Identity();
  pin::Data::Matrix6x J6, Jd6;
  void init();
  void compute(const Vec& q, const Vec& v, NominalState& s);
  // the origin of frame f [world] at the state of the last compute()
  Eigen::Vector3d frame_origin(pin::FrameIndex f);
};

// damped_inverse, manipulability and task_space_dynamics of vicontrol/robot/task_dynamics.py
inline void task_dynamics(const NominalState& s, double threshold, double max_damping, TaskDynamics& td) {
  const Eigen::Index m = s.J.rows();
  td.Minv_JT.noalias() = s.Minv * s.J.transpose();
  td.A.noalias() = s.J * td.Minv_JT;
  Mat& A = td.A;  // symmetrised in place below for m != 2
  double s_min, d = 0.0, a = 0, b = 0, c = 0;
  if (m == 2) {
    a = A(0, 0); b = 0.5 * (A(0, 1) + A(1, 0)); c = A(1, 1);
    double half_tr = 0.5 * (a + c);
    s_min = half_tr - std::sqrt(std::max(half_tr * half_tr - (a * c - b * b), 0.0));
  } else {
    td.A_sym = 0.5 * (A + A.transpose());
    A.swap(td.A_sym);  // A is the symmetric part now (its buffers exchanged, no copy)
    td.eigen.compute(A, Eigen::EigenvaluesOnly);
    s_min = td.eigen.eigenvalues()(0);
  }
  if (s_min < threshold) {
    double r = 1.0 - std::max(s_min, 0.0) / threshold;
    d = max_damping * r * r;
  }
  if (m == 2) {
    double a_ = a + d, c_ = c + d, det = a_ * c_ - b * b;
    td.M_x.resize(2, 2);
    td.M_x << c_ / det, -b / det, -b / det, a_ / det;
  } else {
    td.A_damped = A + d * Mat::Identity(m, m);
    // A_damped.inverse() as Eigen computes it (PartialPivLU's solve of P I by L, then by U),
    // without the three temporaries its solve() allocates
    td.lu.compute(td.A_damped);
    td.A_inv = td.lu.permutationP() * Mat::Identity(m, m);
    td.lu.matrixLU().triangularView<Eigen::UnitLower>().solveInPlace(td.A_inv);
    td.lu.matrixLU().triangularView<Eigen::Upper>().solveInPlace(td.A_inv);
    td.M_x = 0.5 * (td.A_inv + td.A_inv.transpose());
  }
  td.damping = d;
  td.J_bar.noalias() = td.Minv_JT * td.M_x;
  // C_x = J_bar^T C J_bar - M_x Jdot J_bar, one product at a time into the kept buffers
  td.JbarT_C.noalias() = td.J_bar.transpose() * s.C;
  td.C_x.noalias() = td.JbarT_C * td.J_bar;
  td.Mx_Jdot.noalias() = td.M_x * s.Jdot;
  td.C_x.noalias() -= td.Mx_Jdot * td.J_bar;
  td.G_x.noalias() = td.J_bar.transpose() * s.G;
  td.JJ.noalias() = s.J * s.J.transpose();
  const Mat& JJ = td.JJ;
  if (m == 2) td.manipulability = std::sqrt(std::max(JJ(0, 0) * JJ(1, 1) - JJ(0, 1) * JJ(1, 0), 0.0));
  // JJ.determinant() is, for a dynamic size, this LU's determinant (the kept LU, refactored)
  else td.manipulability = std::sqrt(std::max(td.lu.compute(JJ).determinant(), 0.0));
}

// The generator's reference at one step (vicontrol/generators/base.py Reference).
struct Reference {
  Vec X, Xdot, Xddot, d;
  bool in_contact = false;
  double f_d = 0.0;
};

// FuzzySystem.basis_batch_unchecked of vicontrol/fuzzy/system.py
struct Fuzzy {
  bool grid = true;
  std::vector<int> counts;      // sets per input
  Vec centers, inv_widths;      // flattened over inputs
  Eigen::MatrixXi flat_idx;     // (n_inputs, n_rules), for the diagonal rule base
  long n_rules = 0;
  // basis()'s work, kept between calls so that a call allocates nothing: per input, its
  // normalised memberships and the products over the inputs up to it (each its own size);
  // for the diagonal rule base, the log-memberships and the basis
  std::vector<Vec> memberships, products;
  Vec logmu, diagonal_basis;
  // the basis (n_rules) of one input vector x (n_inputs), valid until the next call
  const Vec& basis(const Vec& x) {
    const int n = int(counts.size());
    if (grid) {
      if (int(products.size()) != n) { memberships.resize(n); products.resize(n); }
      int off = 0;
      for (int i = 0; i < n; ++i) {
        const int qi = counts[i];
        Vec& e = memberships[i];
        e.resize(qi);
        double amax = -std::numeric_limits<double>::infinity();
        for (int l = 0; l < qi; ++l) {
          double z = (x[i] - centers[off + l]) * inv_widths[off + l];
          e[l] = -(z * z);
          amax = std::max(amax, e[l]);
        }
        double sum = 0.0;
        for (int l = 0; l < qi; ++l) { e[l] = std::exp(e[l] - amax); sum += e[l]; }
        for (int l = 0; l < qi; ++l) e[l] /= sum;
        if (i == 0) products[0] = e;
        else {
          const Vec& acc = products[i - 1];
          Vec& nxt = products[i];
          nxt.resize(acc.size() * qi);
          for (Eigen::Index r = 0; r < acc.size(); ++r)
            for (int l = 0; l < qi; ++l) nxt[r * qi + l] = acc[r] * e[l];
        }
        off += qi;
      }
      return products[n - 1];
    }
    // diagonal: a_j = sum_i log mu_{i, l_i(j)}(x_i)
    logmu.resize(centers.size());
    int off = 0;
    for (int i = 0; i < n; ++i) {
      for (int l = 0; l < counts[i]; ++l) {
        double z = (x[i] - centers[off + l]) * inv_widths[off + l];
        logmu[off + l] = -(z * z);
      }
      off += counts[i];
    }
    Vec& out = diagonal_basis;
    out.resize(n_rules);
    for (long r = 0; r < n_rules; ++r) {
      double a = 0.0;
      for (int i = 0; i < n; ++i) a += logmu[flat_idx(i, r)];
      out[r] = a;
    }
    double amax = out.maxCoeff();
    out.array() -= amax;
    out = out.array().exp();
    out /= out.sum();
    return out;
  }
};

struct Limit {
  bool rate = false;  // RateLimit, else EffortLimit
  Vec value;
  bool has_prev = false;
  Vec prev;
  void apply(Vec& tau, double period) const {
    if (rate) {
      if (!has_prev) return;
      tau = tau.cwiseMax(prev - value * period).cwiseMin(prev + value * period);
    } else {
      tau = tau.cwiseMax(-value).cwiseMin(value);
    }
  }
  void applied(const Vec& tau) { if (rate) { prev = tau; has_prev = true; } }
};

// The joint angles (nv) of q: a continuous joint's from its (cos, sin) pair at idx_q[j], any
// other joint's coordinate; with `previous`, each continuous angle is unwrapped to the turn
// nearest its previous value (the recorded q of simulator.py)
inline void joint_angles(const Vec& q, const std::vector<int>& idx_q, const std::vector<int>& continuous,
                         const Vec* previous, Vec& out) {
  const int nv = int(idx_q.size());
  out.resize(nv);
  for (int j = 0; j < nv; ++j) {
    if (continuous[j]) {
      double a = std::atan2(q[idx_q[j] + 1], q[idx_q[j]]);
      if (previous) a += 2.0 * M_PI * std::nearbyint(((*previous)[j] - a) / (2.0 * M_PI));
      out[j] = a;
    } else out[j] = q[idx_q[j]];
  }
}

// BoundPosture.add_torque of vicontrol/controllers/posture.py
struct Posture {
  bool on = false;
  double stiffness = 0, damping = 0, limit_stiffness = 0;
  Vec target, target_q, lo_edge, hi_edge;
  bool band = false;
  Vec difference, angles;  // add_torque()'s work on continuous joints, kept between steps
  void add_torque(const pin::Model& model, Vec& tau0, const Vec& q, const Vec& v,
                  const std::vector<int>& cont_iq, const std::vector<int>& cont_flag);
};

struct LawInfo {  // the recorded ctrl_ values of one step
  Vec s, fls_output;
  double theta_norm = NaN;
};

struct Law {
  enum Kind { FBAVIC, IMPEDANCE } kind = FBAVIC;
  int m = 0;
  // FBAVIC
  Vec k_s, w0;
  double lambda_free = 2, lambda_contact = 0.1, lambda_contact_motion = 0.1, robust_width = 0.01;
  int robust = 0;  // 0 sign, 1 sat, 2 tanh
  bool model_ff = true, force_ff = true, contact_force_error = true;
  Fuzzy fls;
  double gamma = 100, eta = 0.01, theta_bound = NaN;
  int anti_windup = 0;  // 0 conditional, 1 leakage, 2 none
  Mat theta;            // (p, m)
  bool has_prev_force_error = false;
  double prev_force_error = 0;
  Mat xi;               // (m, p) of the last wrench
  bool pending = false;
  // impedance
  Vec K, D, zeta;
  bool has_D = false;
  // wrench()'s and after_limits()'s work, kept between steps so that a step allocates
  // nothing: the errors, Lambda e and its rate, s, the FLS input and output, the robust
  // term, the feedforward's right-hand sides and products, the impedance's damping gain, the
  // s the adaptive law uses
  Vec e_s, e_s_dot, e_t, e_t_dot, lambda_e, lambda_e_dot, s, fls_input = Vec(3), fls_output, u;
  Vec ff_acceleration, ff_velocity, inertia_term, coriolis_term, damping_gain, s_adapt;

  void reset() {
    if (kind == FBAVIC) theta = Mat::Zero(fls.n_rules, m);
    has_prev_force_error = false;
    pending = false;
  }

  // the task wrench w of one step
  void wrench(const NominalState& st, const TaskDynamics& td, const Reference& ref,
              const Vec& force_task_measured, double force_normal_measured, double period,
              LawInfo& info, Vec& w) {
    if (kind == IMPEDANCE) {
      if (!has_D) damping_gain = 2.0 * zeta.array() * (K.array() * td.M_x.diagonal().array()).sqrt();
      const Vec& Dv = has_D ? D : damping_gain;
      inertia_term.noalias() = td.M_x * ref.Xddot;
      coriolis_term.noalias() = td.C_x * ref.Xdot;
      w = inertia_term + coriolis_term + td.G_x + K.cwiseProduct(ref.X - st.X)
          + Dv.cwiseProduct(ref.Xdot - st.Xdot);
      if (force_ff) w = w + force_task_measured;
      return;
    }
    e_s = ref.X - st.X;
    e_s_dot = ref.Xdot - st.Xdot;
    const Vec& d = ref.d;
    if (ref.in_contact && contact_force_error) {
      e_t = e_s - d * d.dot(e_s);
      e_t_dot = e_s_dot - d * d.dot(e_s_dot);
      double fe = ref.f_d - force_normal_measured;
      double fe_dot = has_prev_force_error ? (fe - prev_force_error) / period : 0.0;
      prev_force_error = fe;
      has_prev_force_error = true;
      lambda_e = lambda_contact_motion * e_t + d * (lambda_contact * fe);
      lambda_e_dot = lambda_contact_motion * e_t_dot + d * (lambda_contact * fe_dot);
    } else if (ref.in_contact) {
      has_prev_force_error = false;
      lambda_e = lambda_contact_motion * (e_s - d * d.dot(e_s)) + d * (lambda_free * d.dot(e_s));
      lambda_e_dot = lambda_contact_motion * (e_s_dot - d * d.dot(e_s_dot)) + d * (lambda_free * d.dot(e_s_dot));
    } else {
      has_prev_force_error = false;
      lambda_e = lambda_free * e_s;
      lambda_e_dot = lambda_free * e_s_dot;
    }
    s = e_s_dot + lambda_e;
    xi.resize(m, fls.n_rules);
    fls_output.resize(m);
    for (int j = 0; j < m; ++j) {
      fls_input << st.X[j], st.Xdot[j], lambda_e[j];
      const Vec& b = fls.basis(fls_input);
      xi.row(j) = b.transpose();
      fls_output[j] = b.dot(theta.col(j));
    }
    u.resize(m);
    for (int j = 0; j < m; ++j) {
      if (robust == 0) u[j] = w0[j] * double((s[j] > 0) - (s[j] < 0));
      else if (robust == 1) u[j] = w0[j] * std::min(std::max(s[j] / robust_width, -1.0), 1.0);
      else u[j] = w0[j] * std::tanh(s[j] / robust_width);
      if (std::isnan(s[j])) u[j] = NaN;
    }
    w = k_s.cwiseProduct(s) + fls_output + u;
    if (force_ff) w = w + force_task_measured;
    if (model_ff) {  // w + M_x (Xddot_r + Lambda e_dot) + C_x (Xdot_r + Lambda e) + G_x
      ff_acceleration = ref.Xddot + lambda_e_dot;
      ff_velocity = ref.Xdot + lambda_e;
      inertia_term.noalias() = td.M_x * ff_acceleration;
      coriolis_term.noalias() = td.C_x * ff_velocity;
      w = w + inertia_term + coriolis_term + td.G_x;
    }
    pending = true;
    info.s = s;
    info.fls_output = fls_output;
  }

  // after_limits: Eq. (41) with anti-windup, then ||Theta||_F
  void after_limits(bool saturated, double period, LawInfo& info) {
    if (kind != FBAVIC) return;
    if (pending) {
      pending = false;
      bool skip = false;
      s_adapt = s;  // the s of Eq. (41): the wrench's (kept), or zero under leakage
      if (saturated && anti_windup != 2) {
        if (anti_windup == 0) skip = true;
        else s_adapt.setZero();
      }
      if (!skip) {
        const double g = period * gamma;
        for (Eigen::Index p = 0; p < theta.rows(); ++p)
          for (Eigen::Index j = 0; j < theta.cols(); ++j)
            theta(p, j) += g * (xi(j, p) * s_adapt[j] - eta * theta(p, j));
        if (!std::isnan(theta_bound)) {
          double norm = std::sqrt(theta.squaredNorm());
          if (norm > theta_bound) theta *= theta_bound / norm;
        }
      }
    }
    info.theta_norm = std::sqrt(theta.squaredNorm());
  }
};

}  // namespace vc
