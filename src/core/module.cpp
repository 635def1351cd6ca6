// vicontrol's compiled core: the whole simulation loop of vicontrol/simulation/simulator.py in
// C++ on Pinocchio, bound with nanobind. Python builds and validates the scenario and hands
// plain parameters (vicontrol/simulation/compiled.py); the core returns the record arrays and
// what the safety checks found, and Python writes the messages with its own code.
#include <pinocchio/serialization/model.hpp>
#include <pinocchio/spatial/explog.hpp>

#include <nanobind/stl/vector.h>

#include <chrono>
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

static void load_model(pin::Model& model, const nb::dict& p, const char* key, const Vec& gravity) {
  model.loadFromString(text(p, key));
  model.gravity.linear(gravity.head<3>());
}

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
  // sensor
  bool sensor_perfect = true, sensor_filter = false;
  double noise_std = 0, sensor_alpha = 1;
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  RowMat noise;  // (n_steps, 3)
  // the torque channel of measure_wrench (sensing.py): its bias and noise (n_steps, 3)
  double torque_noise_std = 0;
  Eigen::Vector3d torque_bias = Eigen::Vector3d::Zero();
  RowMat torque_noise;
  std::vector<std::string> gen_keys;

  void parse(const nb::dict& p) {
    nb::dict st = sub(p, "settings");
    n_steps = integer(st, "n_steps");
    substeps = integer(st, "substeps");
    period = num(st, "control_period");
    dt = num(st, "dt");
    divergence_bound = num(st, "divergence_bound");
    max_force = num(st, "max_force");
    max_depth = num(st, "max_depth");
    manipulability_warning = num(st, "manipulability_warning");
    strict_limits = flag(st, "strict_limits");
    std::string pol = text(st, "joint_limits");
    joint_policy = pol == "stop" ? 0 : pol == "warn" ? 1 : 2;

    Vec gravity = vec(p, "plant_gravity");
    load_model(plant.model, p, "plant_model", gravity);
    plant.init();
    plant.fid = pin::FrameIndex(integer(p, "frame_id"));
    plant.dt = dt;
    plant.euler = text(st, "integrator") == "euler";
    load_model(nominal.model, p, "nominal_model", vec(p, "nominal_gravity"));
    nominal.init();
    nominal.fid = pin::FrameIndex(integer(p, "nominal_frame_id"));
    Vec r = vec(p, "rows");
    for (Eigen::Index i = 0; i < r.size(); ++i) rows.push_back(int(r[i]));
    nominal.rows = rows;
    int n_rot = 0;
    for (int r_i : rows) n_rot += r_i >= 3;
    has_rotation = n_rot > 0;
    full_rotation = n_rot == 3;
    nominal.has_rotation = has_rotation;
    has_orientation = has(p, "R_d");
    if (has_orientation) R_d = mat(p, "R_d");
    Vec ci = vec(p, "joint_idx_q"), cf = vec(p, "joint_continuous");
    for (Eigen::Index i = 0; i < ci.size(); ++i) { cont_iq.push_back(int(ci[i])); cont_flag.push_back(int(cf[i])); }
    q0 = vec(p, "q0");
    v0 = vec(p, "v0");
    lower = vec(p, "lower");
    upper = vec(p, "upper");
    force_direction = vec(p, "force_direction");
    X_d = mat(p, "X_d");
    Xdot_d = mat(p, "Xdot_d");
    Xddot_d = mat(p, "Xddot_d");
    f_d = vec(p, "f_d");

    if (has(p, "environment")) {
      nb::dict e = sub(p, "environment");
      plant.has_env = true;
      plant.normal = vec(e, "normal").head<3>();
      plant.normal_offset = num(e, "normal_offset");
      plant.tool_radius = num(e, "tool_radius");
      follow = flag(e, "follow");
      record_normal = vec(e, "record_normal").head<3>();
      std::string surface = text(e, "surface");
      Solid& S = plant.solid;
      S.kind = surface == "plane" ? Solid::PLANE : surface == "sphere" ? Solid::SPHERE
             : surface == "cylinder" ? Solid::CYLINDER : Solid::BOX;
      if (S.kind != Solid::PLANE) {
        S.centre = vec(e, "centre").head<3>();
        S.radius = num(e, "radius");
        S.length = num(e, "length");
        S.axis = vec(e, "axis").head<3>();
        S.on_axis = vec(e, "on_axis").head<3>();
        S.half = vec(e, "half_extents").head<3>();
        S.R = mat(e, "rotation");
      } else if (plant.tool_radius != 0.0) {
        plant.normal_offset += plant.tool_radius;  // the tip's centre meets the plane moved out
      }
      std::string kind = text(e, "model");
      ContactLaw& L = plant.law;
      if (kind == "duffing") { L.kind = ContactLaw::DUFFING; L.a1 = num(e, "a1"); L.a2 = num(e, "a2"); }
      else if (kind == "linear") { L.kind = ContactLaw::LINEAR; L.k = num(e, "k"); L.b = num(e, "b"); }
      else { L.kind = ContactLaw::HUNT_CROSSLEY; L.k = num(e, "k"); L.n = num(e, "n"); L.lam = num(e, "lam"); }
    }
    nb::dict dd = sub(p, "disturbance");
    std::string dk = text(dd, "kind");
    Disturbance& D = plant.dist;
    D.substeps = substeps;
    if (dk == "none") D.kind = Disturbance::NONE;
    else if (dk == "paper") { D.kind = Disturbance::PAPER; D.amplitude = num(dd, "amplitude"); D.frequency = num(dd, "frequency"); }
    else if (dk == "constant") { D.kind = Disturbance::CONSTANT; D.values = vec(dd, "values"); }
    else if (dk == "sinusoid") {
      D.kind = Disturbance::SINUSOID; D.amplitudes = vec(dd, "amplitudes");
      D.frequencies = vec(dd, "frequencies"); D.phases = vec(dd, "phases");
    } else { D.kind = Disturbance::SAMPLED; D.sampled = mat(dd, "samples"); }

    nb::dict s = sub(p, "sensor");
    sensor_perfect = flag(s, "perfect");
    noise_std = num(s, "noise_std");
    bias = vec(s, "bias").head<3>();
    sensor_filter = flag(s, "filter");
    sensor_alpha = num(s, "alpha");
    if (noise_std > 0.0) noise = mat(s, "noise");
    torque_noise_std = num(s, "torque_noise_std");
    torque_bias = vec(s, "torque_bias").head<3>();
    if (torque_noise_std > 0.0) torque_noise = mat(s, "torque_noise");

    nb::dict c = sub(p, "controller");
    sing_threshold = num(c, "sing_threshold");
    sing_max_damping = num(c, "sing_max_damping");
    nb::list lims = nb::cast<nb::list>(c["limits"]);
    for (nb::handle h : lims) {
      nb::dict l = nb::cast<nb::dict>(h);
      Limit L;
      L.rate = text(l, "kind") == "rate";
      L.value = vec(l, "value");
      limits.push_back(L);
    }
    redundant = flag(c, "redundant");
    if (has(c, "posture")) {
      nb::dict ps = sub(c, "posture");
      posture.on = true;
      posture.stiffness = num(ps, "stiffness");
      posture.damping = num(ps, "damping");
      posture.limit_stiffness = num(ps, "limit_stiffness");
      posture.target = vec(ps, "target");
      posture.target_q = vec(ps, "target_q");
      posture.band = flag(ps, "band");
      if (posture.band) { posture.lo_edge = vec(ps, "lo_edge"); posture.hi_edge = vec(ps, "hi_edge"); }
    }
    nb::dict lw = sub(c, "law");
    law.m = int(rows.size());
    law.force_ff = flag(lw, "force_feedforward");
    if (text(lw, "kind") == "impedance") {
      law.kind = Law::IMPEDANCE;
      law.K = vec(lw, "K");
      law.has_D = has(lw, "D");
      if (law.has_D) law.D = vec(lw, "D");
      law.zeta = vec(lw, "zeta");
    } else {
      law.kind = Law::FBAVIC;
      law.k_s = vec(lw, "k_s");
      law.w0 = vec(lw, "w0");
      law.lambda_free = num(lw, "lambda_free");
      law.lambda_contact = num(lw, "lambda_contact");
      law.lambda_contact_motion = num(lw, "lambda_contact_motion");
      law.robust_width = num(lw, "robust_width");
      std::string rb = text(lw, "robust");
      law.robust = rb == "sign" ? 0 : rb == "sat" ? 1 : 2;
      law.model_ff = flag(lw, "model_feedforward");
      law.contact_force_error = text(lw, "contact_error") == "force";
      law.gamma = num(lw, "gamma");
      law.eta = num(lw, "eta");
      law.theta_bound = num(lw, "theta_bound");
      std::string aw = text(lw, "anti_windup");
      law.anti_windup = aw == "conditional" ? 0 : aw == "leakage" ? 1 : 2;
      Fuzzy& F = law.fls;
      F.grid = text(lw, "rule_base") == "grid";
      Vec counts = vec(lw, "counts");
      for (Eigen::Index i = 0; i < counts.size(); ++i) F.counts.push_back(int(counts[i]));
      F.centers = vec(lw, "centers");
      F.inv_widths = vec(lw, "inv_widths");
      RowMat fi = mat(lw, "flat_idx");
      F.flat_idx = fi.cast<int>();
      F.n_rules = long(fi.cols());
    }
    law.reset();

    has_gen = has(p, "generator");
    if (has_gen) {
      nb::dict g = sub(p, "generator");
      std::string kind = text(g, "kind");
      gen.kind = kind == "constant" ? Generator::CONSTANT : kind == "avitg" ? Generator::AVITG : Generator::PBAVITG;
      gen.m = law.m;
      gen.d = vec(g, "d");
      gen.x_e = num(g, "x_e");
      gen.period = num(g, "period");
      gen.force_ramp = num(g, "force_ramp");
      gen.phase_start = num(g, "phase_start");
      gen.free_m = num(g, "free_m"); gen.free_b = num(g, "free_b"); gen.free_k = num(g, "free_k");
      gen.cb = num(g, "cb"); gen.ck = num(g, "ck");
      gen.c_m = num(g, "c_m"); gen.c_b = num(g, "c_b"); gen.c_k = num(g, "c_k");
      gen.in_contact = flag(g, "in_contact");
      gen.law_active = flag(g, "law_active");
      gen.E_t = vec(g, "E_t"); gen.Ed_t = vec(g, "Ed_t");
      gen.e_n = num(g, "e_n"); gen.ed_n = num(g, "ed_n");
      Vec lr = vec(g, "last_ref"), ld = vec(g, "last_desired");
      gen.last_ref = Motion{lr[0], lr[1], lr[2]};
      gen.last_desired = Motion{ld[0], ld[1], ld[2]};
      gen.sigma = num(g, "sigma");
      gen.alpha = num(g, "alpha");
      gen.min_stiffness = num(g, "min_stiffness");
      gen.model.a1 = num(g, "a1");
      gen.model.a2 = num(g, "a2");
      gen.surface_error = num(g, "surface_error");
      gen.last_ref_X = vec(g, "last_ref_X"); gen.last_ref_Xdot = vec(g, "last_ref_Xdot");
      gen.last_ref_Xddot = vec(g, "last_ref_Xddot"); gen.last_des_X = vec(g, "last_des_X");
      gen.last_des_Xdot = vec(g, "last_des_Xdot"); gen.last_des_Xddot = vec(g, "last_des_Xddot");
    }
  }

  void angles_of(const Vec& q, const Vec* previous, Vec& out) const {
    const int nv = plant.model.nv;
    if (!plant.continuous) { out = q; return; }
    out.resize(nv);
    for (int j = 0; j < nv; ++j) {
      if (cont_flag[j]) {
        double a = std::atan2(q[cont_iq[j] + 1], q[cont_iq[j]]);
        if (previous) a += 2.0 * M_PI * std::nearbyint(((*previous)[j] - a) / (2.0 * M_PI));
        out[j] = a;
      } else out[j] = q[cont_iq[j]];
    }
  }

  nb::dict run(nb::object progress, long max_steps, nb::object stop_check) {
    const int nv = plant.model.nv, m = int(rows.size());
    long N = max_steps > 0 ? std::min(max_steps, n_steps) : n_steps;
    Record rec{{}, N};
    const int S_t = rec.add("t", 1), S_q = rec.add("q", nv), S_v = rec.add("v", nv),
              S_tau = rec.add("tau_applied", nv), S_cmd = rec.add("tau_commanded", nv),
              S_X = rec.add("X", m), S_Xd = rec.add("Xdot", m), S_Xdes = rec.add("X_d", m),
              S_Xddes = rec.add("Xdot_d", m), S_Xr = rec.add("X_r", m), S_Xdr = rec.add("Xdot_r", m),
              S_Xddr = rec.add("Xddot_r", m), S_F = rec.add("force_task", m),
              S_Fm = rec.add("force_task_measured", m), S_f = rec.add("force_normal", 1),
              S_fm = rec.add("force_normal_measured", 1), S_fd = rec.add("force_normal_desired", 1),
              S_D = rec.add("depth", 1), S_sat = rec.add("saturated", nv), S_in = rec.add("in_contact", 1),
              S_ph = rec.add("contact_phase", 1);
    const int S_oe = has_orientation ? rec.add("orientation_error", 1) : -1;
    int S_gen = -1;
    if (has_gen) {
      static const char* keys_avitg[] = {"m_d", "b_d", "k_d", "phi", "B_d_t"};
      static const char* keys_pb[] = {"m_d", "b_d", "k_d", "phi", "f_r", "M_d_t", "B_d_t", "K_d_t"};
      for (int i = 0; i < gen.n_info(); ++i) {
        std::string key = gen.kind == Generator::PBAVITG ? keys_pb[i] : keys_avitg[i];
        int idx = rec.add("gen_" + key, 1);
        if (i == 0) S_gen = idx;
      }
    }
    int S_s = -1, S_fls = -1, S_th = -1;
    if (law.kind == Law::FBAVIC) {
      S_s = rec.add("ctrl_s", m); S_fls = rec.add("ctrl_fls_output", m); S_th = rec.add("ctrl_theta_norm", 1);
    }
    const int S_mu = rec.add("ctrl_manipulability", 1), S_damp = rec.add("ctrl_damping", 1);

    Vec q = q0, v = v0, angles, prev_angles;
    angles_of(q, nullptr, angles);
    law.reset();
    for (Limit& L : limits) L.has_prev = false;
    nb::list events;
    nb::object stop = nb::none();
    std::string status = "completed";
    long every = std::max(1L, n_steps / 100), count = 0, k = 0;
    bool saturated_before = false, warned_manip = false, has_y = false, has_ty = false;
    std::vector<bool> warned_joint(nv, false);
    Eigen::Vector3d y = Eigen::Vector3d::Zero(), ty = Eigen::Vector3d::Zero();
    NominalState st;
    TaskDynamics td;
    Reference ref;
    GenInfo ginfo;
    LawInfo linfo;
    Eigen::Vector3d normal = record_normal;
    auto t0 = std::chrono::steady_clock::now();
    for (k = 0; k < N; ++k) {
      const double t = double(k) * period;
      double depth, fn;
      plant.contact(q, v, depth, fn);
      if (follow) normal = plant.local_normal;
      Eigen::Vector3d fw = plant.has_env ? Eigen::Vector3d(fn * -normal) : Eigen::Vector3d::Zero();
      Eigen::Vector3d fwm = fw, twm = Eigen::Vector3d::Zero();  // measured force, torque
      double fnm = fn;
      double orientation_error = NaN;
      if (has_orientation) nominal.R_ref = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(R_d.row(k).data());
      if (!sensor_perfect) {
        Eigen::Vector3d x = fw + bias;
        if (noise_std > 0.0) x += noise_std * noise.row(k).transpose();
        if (sensor_filter) {
          if (!has_y) { y = x; has_y = true; fwm = x; }
          else { y += sensor_alpha * (x - y); fwm = y; }
        } else fwm = x;
        fnm = plant.has_env ? -(normal.dot(fwm)) : 0.0;
        if (has_rotation) {  // the true torque is zero: a point contact at the frame's origin
          Eigen::Vector3d tw = Eigen::Vector3d::Zero() + torque_bias;
          if (torque_noise_std > 0.0) tw = tw + torque_noise_std * torque_noise.row(k).transpose();
          if (sensor_filter) {
            if (!has_ty) { ty = tw; has_ty = true; twm = tw; }
            else { ty += sensor_alpha * (tw - ty); twm = ty; }
          } else twm = tw;
        }
      }
      // the wrench at the task frame: the contact point is its origin, no torque
      Vec ftm(m), ft(m);
      for (int i = 0; i < m; ++i) {
        ftm[i] = rows[i] < 3 ? fwm[rows[i]] : twm[rows[i] - 3];
        ft[i] = rows[i] < 3 ? fw[rows[i]] : 0.0;
      }
      nominal.compute(q, v, st);
      if (has_orientation) {
        if (full_rotation) {
          double sq = 0.0;
          for (int i = 0; i < m; ++i) if (rows[i] >= 3) sq += st.X[i] * st.X[i];
          orientation_error = std::sqrt(sq);
        } else {
          const Eigen::Matrix3d RdRt = nominal.R_ref * nominal.data.oMf[nominal.fid].rotation().transpose();
          Eigen::Vector3d e = pin::log3(RdRt);
          orientation_error = std::sqrt(e.dot(e));
        }
      }
      Vec Xd = X_d.row(k).transpose(), Xdd = Xdot_d.row(k).transpose(), Xddd = Xddot_d.row(k).transpose();
      if (has_gen && follow) {  // task_force_direction of robot/task_frame.py, then the surface
        Vec dn = Vec::Zero(m);
        for (int i = 0; i < m; ++i) if (rows[i] < 3) dn[i] = -normal[rows[i]];
        const double norm = std::sqrt(dn.dot(dn));
        if (!(norm < 1e-9)) {
          dn = dn / norm;
          const Eigen::Vector3d p = nominal.data.oMf[nominal.fid].translation();
          Eigen::Vector3d unused;
          const double signed_distance = plant.solid.distance_and_normal(p, unused) - plant.tool_radius;
          const Eigen::Vector3d point = p - signed_distance * normal;
          Vec tp = Vec::Zero(m);
          for (int i = 0; i < m; ++i) if (rows[i] < 3) tp[i] = point[rows[i]];
          gen.follow_surface(dn, dn.dot(tp));
        }
      }
      if (has_gen) gen.step(t, Xd, Xdd, Xddd, f_d[k], fnm, saturated_before, ref, ginfo);
      else { ref.X = Xd; ref.Xdot = Xdd; ref.Xddot = Xddd; ref.in_contact = false; ref.f_d = 0.0; ref.d = force_direction; }
      task_dynamics(st, sing_threshold, sing_max_damping, td);
      Vec w = law.wrench(st, td, ref, ftm, fnm, period, linfo);
      Vec tau_cmd = st.J.transpose() * w;
      if (redundant) {
        Vec tau0 = st.G;
        if (posture.on) posture.add_torque(nominal.model, tau0, q, v, cont_iq, cont_flag);
        tau_cmd = tau_cmd + (tau0 - st.J.transpose() * (td.J_bar.transpose() * tau0));
      }
      Vec tau = tau_cmd;
      for (const Limit& L : limits) L.apply(tau, period);
      for (Limit& L : limits) L.applied(tau);
      Vec sat(nv);
      bool any_sat = false;
      for (int j = 0; j < nv; ++j) { bool s = tau[j] != tau_cmd[j]; sat[j] = s; any_sat |= s; }
      law.after_limits(any_sat, period, linfo);
      if (!tau_cmd.allFinite()) {
        stop = nb::make_tuple("torque_commanded", k, t, nb::cast(tau_cmd));
        status = "stopped";
        count = k;
        break;
      }
      saturated_before = any_sat;
      rec.put(S_t, k, t); rec.put(S_q, k, angles); rec.put(S_v, k, v); rec.put(S_tau, k, tau);
      rec.put(S_cmd, k, tau_cmd); rec.put(S_X, k, st.X); rec.put(S_Xd, k, st.Xdot); rec.put(S_Xdes, k, Xd);
      rec.put(S_Xddes, k, Xdd); rec.put(S_Xr, k, ref.X); rec.put(S_Xdr, k, ref.Xdot); rec.put(S_Xddr, k, ref.Xddot);
      rec.put(S_F, k, ft); rec.put(S_Fm, k, ftm); rec.put(S_f, k, fn); rec.put(S_fm, k, fnm);
      rec.put(S_fd, k, ref.f_d); rec.put(S_D, k, depth); rec.put(S_sat, k, sat);
      rec.put(S_in, k, depth > 0.0 ? 1.0 : 0.0); rec.put(S_ph, k, ref.in_contact ? 1.0 : 0.0);
      if (S_oe >= 0) rec.put(S_oe, k, orientation_error);
      if (has_gen) for (int i = 0; i < gen.n_info(); ++i) rec.put(S_gen + i, k, ginfo.v[i]);
      if (law.kind == Law::FBAVIC) { rec.put(S_s, k, linfo.s); rec.put(S_fls, k, linfo.fls_output); rec.put(S_th, k, linfo.theta_norm); }
      rec.put(S_mu, k, td.manipulability); rec.put(S_damp, k, td.damping);
      count = k + 1;
      if (!progress.is_none() && k % every == 0) progress(double(k) / double(n_steps));
      if ((k & 63) == 0) {  // Ctrl-C (Python's handlers run here) and the caller's stop check
        bool stopped = false;
        if (PyErr_CheckSignals() != 0) {
          if (!PyErr_ExceptionMatches(PyExc_KeyboardInterrupt)) throw nb::python_error();
          PyErr_Clear();
          stopped = true;
        } else if (!stop_check.is_none()) {
          try {
            stop_check();
          } catch (nb::python_error& e) {
            if (!e.matches(PyExc_KeyboardInterrupt)) throw;
            stopped = true;
          }
        }
        if (stopped) { status = "interrupted"; break; }
      }
      // safety.after_control
      if (!warned_manip && !std::isnan(manipulability_warning) && td.manipulability < manipulability_warning) {
        warned_manip = true;
        events.append(nb::make_tuple("manipulability", k, t, td.manipulability, td.damping));
      }
      Vec err = st.X - ref.X;
      if ((strict_limits && any_sat) || (!std::isnan(max_force) && fn > max_force) ||
          (!std::isnan(max_depth) && depth > max_depth) || std::sqrt(err.dot(err)) > divergence_bound) {
        stop = nb::make_tuple("after_control", k, t);
        status = "stopped";
        break;
      }
      if (k == N - 1) break;
      plant.integrate(q, v, tau, t, substeps, k);
      prev_angles = angles;
      angles_of(q, &prev_angles, angles);
      // safety.after_integration
      bool bad = !(angles.allFinite() && v.allFinite());
      int jout = -1;
      if (!bad && joint_policy != 2) {
        for (int j = 0; j < nv; ++j)
          if ((angles[j] - lower[j]) * (upper[j] - angles[j]) < 0.0) { jout = j; break; }
        if (jout >= 0)
          for (int j = 0; j < nv; ++j) if (angles[j] < lower[j] || angles[j] > upper[j]) { jout = j; break; }
      }
      if (bad || (jout >= 0 && joint_policy == 0)) {
        stop = nb::make_tuple("after_integration", k, t, nb::cast(angles), nb::cast(v));
        status = "stopped";
        break;
      }
      if (jout >= 0 && !warned_joint[jout]) {
        warned_joint[jout] = true;
        events.append(nb::make_tuple("joint_limit", k, t, nb::cast(angles), nb::cast(v)));
      }
    }
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nb::list signals;
    for (Signal& s : rec.signals)
      signals.append(nb::make_tuple(s.name, s.width, nb::cast(RowMat(s.data.topRows(count)))));
    nb::dict out;
    out["signals"] = signals;
    out["count"] = count;
    out["k"] = k;
    out["steps_run"] = std::min(k + 1, N);
    out["status"] = status;
    out["stop"] = stop;
    out["events"] = events;
    out["loop_seconds"] = seconds;
    return out;
  }

  // The bare Pinocchio calls of one controller step, timed: the plant's ABA evaluations (with
  // the contact's kinematics and Jacobian) and the controller's model terms.
  double floor_seconds(long steps) {
    const int evals = plant.euler ? int(substeps) : int(4 * substeps);
    Vec q = q0, v = v0, tau = Vec::Zero(plant.model.nv), a;
    NominalState st;
    double sink = 0;
    auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < steps; ++k) {
      for (int e = 0; e < evals; ++e) sink += plant.bare_evaluation(q, v, tau);
      nominal.compute(q, v, st);
      sink += st.X[0];
    }
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (sink == 12345.678) s += 0;  // keep the calls
    return s;
  }
};

}  // namespace vc

NB_MODULE(_vicontrol_core, mod) {
  namespace nb = nanobind;
  mod.attr("pinocchio_version") = PINOCCHIO_VERSION;
  mod.def("run", [](nb::dict params, nb::object progress, long max_steps, nb::object stop_check) {
    vc::Loop loop;
    loop.parse(params);
    return loop.run(progress, max_steps, stop_check);
  }, nb::arg("params"), nb::arg("progress") = nb::none(), nb::arg("max_steps") = -1,
     nb::arg("stop_check") = nb::none(),
     "Run the loop on plain parameters; returns the record and the safety findings.");
  mod.def("floor_seconds", [](nb::dict params, long steps) {
    vc::Loop loop;
    loop.parse(params);
    return loop.floor_seconds(steps);
  }, nb::arg("params"), nb::arg("steps"),
     "Seconds of the bare Pinocchio calls of `steps` controller steps.");
}
