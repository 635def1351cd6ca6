// Reference generators of vicontrol/generators (base.py, constant.py, avitg.py, pbavitg.py),
// step for step. Python resets the generator and hands over its state after the reset.
#pragma once

#include "control.hpp"

namespace vc {

struct Motion { double x = 0, xdot = 0, xddot = 0; };

struct Duffing {
  double a1 = 0, a2 = 0;
  double depth_for_force(double force) const {
    double f = force;
    if (f == 0.0) return 0.0;
    double af = std::fabs(f), d;
    if (a2 == 0.0) d = af / a1;
    else if (a1 == 0.0) d = std::pow(af / a2, 1.0 / 3.0);
    else {
      double p3 = a1 / (3.0 * a2), h = 0.5 * af / a2;
      double u = std::pow(h + std::hypot(h, std::pow(p3, 1.5)), 1.0 / 3.0);
      double v = p3 / u;
      d = 2.0 * h / (u * u + p3 + v * v);
    }
    d -= (d * (a1 + a2 * d * d) - af) / (a1 + 3.0 * a2 * d * d);
    return std::copysign(d, f);
  }
};

// gen_ values of one step, in the order of the generator's info_keys
struct GenInfo { double v[8]; };

struct Generator {
  enum Kind { CONSTANT, AVITG, PBAVITG } kind = CONSTANT;
  int m = 0;
  Vec d;
  double x_e = 0, period = 1e-3, force_ramp = 0, phase_start = 0;
  double free_m = 1, free_b = 50, free_k = 500, cb = 0, ck = 0;
  double c_m = 1, c_b = 1, c_k = 1;
  bool in_contact = false, law_active = false;
  Vec E_t, Ed_t;
  double e_n = 0, ed_n = 0;
  Motion last_ref, last_desired;
  // the last reference and desired motion as task vectors (re-projected on a new d)
  Vec last_ref_X, last_ref_Xdot, last_ref_Xddot, last_des_X, last_des_Xdot, last_des_Xddot;
  double surface_error = 0;
  // step()'s and follow_surface()'s work, kept between steps: the tangent error's
  // acceleration, the whole errors before a new d, and the tangent projector I - d d^T
  Vec Edd_t, E_whole, Ed_whole;
  Mat P_t;
  // AVITG
  double sigma = 0, e = 0, ed = 0, phi = 0, df_prev = 0;
  // PBAVITG
  Duffing model;
  double alpha = 0, min_stiffness = 1;
  bool approach = true;
  double D = 0, Dd = 0, c_prev = 0, f = 0, fd = 0, xd_prev = 0;

  int n_info() const { return kind == CONSTANT ? 3 : kind == AVITG ? 5 : 8; }

  static double minimum_jerk(double s) {
    s = std::min(std::max(s, 0.0), 1.0);
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
  }
  double g(double Dv) const { return std::max(model.a1 + 3.0 * model.a2 * Dv * Dv, min_stiffness); }
  double force(double Dv) const { return model.a1 * Dv + model.a2 * std::pow(Dv, 3.0); }
  bool force_law_may_start(double Dv, double f_d, double slack) const {
    double fv = force(Dv);
    return fv >= f_d || c_k * (f_d - fv) <= slack * f_d * g(Dv);
  }
  double handover_depth(double f_d) const {
    double lo = 0.0, hi = std::max(model.depth_for_force(std::max(f_d, 0.0)), 0.0);
    if (force_law_may_start(lo, f_d, 1.0)) return lo;
    for (int i = 0; i < 60; ++i) {
      double mid = 0.5 * (lo + hi);
      if (force_law_may_start(mid, f_d, 1.0)) hi = mid; else lo = mid;
    }
    return hi;
  }
  bool law_may_start(const Motion& r) const { return kind == PBAVITG ? r.x >= x_e : true; }

  void enter_contact(const Motion& r, double f_d, double f_meas) {
    if (kind == AVITG) {
      e = x_e - r.x; ed = -r.xdot; phi = 0.0; df_prev = f_meas - f_d;
    } else if (kind == PBAVITG) {
      D = r.x - x_e; Dd = r.xdot; approach = true; phi = 0.0; c_prev = f_meas - f_d;
    }
  }

  void free_info(GenInfo& info) const {
    for (double& x : info.v) x = NaN;
    info.v[0] = free_m; info.v[1] = free_b; info.v[2] = free_k;
  }

  void eq17(double Dv, double xd, double xdd, const Motion& des, double f_d, double f_meas, GenInfo& info) const {
    const double eps = 1e-6, a2 = model.a2;
    double gv = model.a1 + 3.0 * a2 * Dv * Dv, gd = 6.0 * a2 * Dv * xd, gdd = 6.0 * a2 * (xd * xd + Dv * xdd);
    double Xd = des.x - x_e, ev = des.x - (x_e + Dv), edv = des.xdot - xd, eddv = des.xddot - xdd;
    double df = f_meas - f_d;
    bool ok_g = std::fabs(gv) > eps;
    info.v[5] = (std::fabs(eddv) > eps && ok_g)
        ? c_m + df / eddv + c_m / (gv * eddv) * (-6 * a2 * Dv * (xd * xd) + 2 * gd * des.xdot + gdd * Xd) : NaN;
    info.v[6] = (std::fabs(edv) > eps && ok_g) ? c_b + c_b * gd * Xd / (gv * edv) : NaN;
    info.v[7] = (std::fabs(ev) > eps && ok_g) ? c_k + c_k * (gv * Dv - f_d - df + phi) / (gv * ev) : NaN;
  }

  void contact_step(const Motion& des, double f_d, double f_meas, bool hold, double& x_r, double& xd_r,
                    double& xdd_r, GenInfo& info) {
    const double lam = period;
    if (kind == CONSTANT) {
      double e_ddot = ((f_meas - f_d) - c_b * ed_n - c_k * e_n) / c_m;
      ed_n += lam * e_ddot;
      e_n += lam * ed_n;
      info.v[0] = c_m; info.v[1] = c_b; info.v[2] = c_k;
      x_r = des.x - e_n; xd_r = des.xdot - ed_n; xdd_r = des.xddot - e_ddot;
      return;
    }
    if (kind == AVITG) {
      double df = f_meas - f_d;
      if (!hold) phi -= sigma * df_prev / c_b;
      df_prev = df;
      double edd = (df - c_b * ed - c_b * phi) / c_m;
      ed += lam * edd;
      e += lam * ed;
      double B_t = std::fabs(ed) > 1e-9 ? c_b + c_b * phi / ed : NaN;
      info.v[0] = c_m; info.v[1] = c_b; info.v[2] = 0.0; info.v[3] = phi; info.v[4] = B_t;
      x_r = x_e - e; xd_r = -ed; xdd_r = -edd;
      return;
    }
    // PBAVITG
    if (approach && force_law_may_start(D, f_d, 2.0)) {
      approach = false;
      f = force(D);
      fd = g(D) * Dd;
      xd_prev = Dd;
      phi = 0.0;
      c_prev = f_meas - f_d;
    }
    if (approach) {
      double Ddd = -(free_b * Dd + free_k * (D - handover_depth(f_d))) / free_m;
      Dd += lam * Ddd;
      D += lam * Dd;
      info.v[0] = free_m; info.v[1] = free_b; info.v[2] = free_k; info.v[3] = phi; info.v[4] = force(D);
      eq17(D, Dd, Ddd, des, f_d, f_meas, info);
      x_r = x_e + D; xd_r = Dd; xdd_r = Ddd;
      return;
    }
    if (!hold) phi -= alpha * c_prev;
    c_prev = f_meas - f_d;
    double fdd = (c_k * phi - c_b * fd - c_k * (f - f_d)) / c_m;
    fd += lam * fdd;
    f += lam * fd;
    double Dv = model.depth_for_force(f);
    double xd = fd / g(Dv);
    double xdd = (xd - xd_prev) / lam;
    xd_prev = xd;
    info.v[0] = c_m; info.v[1] = c_b; info.v[2] = c_k; info.v[3] = phi; info.v[4] = f;
    eq17(Dv, xd, xdd, des, f_d, f_meas, info);
    x_r = x_e + Dv; xd_r = xd; xdd_r = xdd;
  }

  // ReferenceGenerator.follow_surface of base.py: the local tangent plane, each step
  void follow_surface(const Vec& dn, double surface_offset) {
    x_e = surface_offset + surface_error;
    if (dn == d) return;
    E_whole = E_t + d * e_n;
    Ed_whole = Ed_t + d * ed_n;
    d = dn;
    P_t.noalias() = Mat::Identity(m, m) - d * d.transpose();
    E_t.noalias() = P_t * E_whole;
    Ed_t.noalias() = P_t * Ed_whole;
    if (!law_active) { e_n = d.dot(E_whole); ed_n = d.dot(Ed_whole); }
    last_ref = Motion{d.dot(last_ref_X), d.dot(last_ref_Xdot), d.dot(last_ref_Xddot)};
    last_desired = Motion{d.dot(last_des_X), d.dot(last_des_Xdot), d.dot(last_des_Xddot)};
  }

  void step(double t, const Vec& X_d, const Vec& Xdot_d, const Vec& Xddot_d, double f_d, double f_meas,
            bool saturated, Reference& ref, GenInfo& info) {
    const double lam = period;
    Edd_t = cb * Ed_t + ck * E_t;
    Ed_t = Ed_t + lam * Edd_t;
    E_t = E_t + lam * Ed_t;
    Motion des{d.dot(X_d), d.dot(Xdot_d), d.dot(Xddot_d)};
    bool want = des.x >= x_e;
    if (want && !in_contact) {
      in_contact = true;
      phase_start = t;
    } else if (!want && in_contact) {
      in_contact = false;
      if (law_active) { e_n = last_desired.x - last_ref.x; ed_n = last_desired.xdot - last_ref.xdot; }
      law_active = false;
    }
    if (in_contact && force_ramp > 0.0) f_d = f_d * minimum_jerk((t - phase_start) / force_ramp);
    if (in_contact && !law_active && law_may_start(last_ref)) {
      law_active = true;
      enter_contact(last_ref, f_d, f_meas);
    }
    double fd_out = in_contact ? f_d : 0.0, x_r, xd_r, xdd_r;
    if (law_active) {
      contact_step(des, f_d, f_meas, saturated, x_r, xd_r, xdd_r, info);
    } else {
      double edd = -(free_b * ed_n + free_k * e_n) / free_m;
      ed_n += lam * edd;
      e_n += lam * ed_n;
      x_r = des.x - e_n; xd_r = des.xdot - ed_n; xdd_r = des.xddot - edd;
      free_info(info);
    }
    last_ref = Motion{x_r, xd_r, xdd_r};
    last_desired = des;
    ref.X = X_d - E_t + d * (x_r - des.x);
    ref.Xdot = Xdot_d - Ed_t + d * (xd_r - des.xdot);
    ref.Xddot = Xddot_d - Edd_t + d * (xdd_r - des.xddot);
    ref.in_contact = in_contact;
    ref.f_d = fd_out;
    ref.d = d;
    last_ref_X = ref.X; last_ref_Xdot = ref.Xdot; last_ref_Xddot = ref.Xddot;
    last_des_X = X_d; last_des_Xdot = Xdot_d; last_des_Xddot = Xddot_d;
  }
};

}  // namespace vc
