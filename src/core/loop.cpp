// The loop of the compiled core, step for step as Simulator._run_python
// (vicontrol/simulation/simulator.py): contact, sensing, the nominal terms, the generator, the
// task law, the null-space posture, the limits, the record, the safety checks, the plant.
#include <pinocchio/spatial/explog.hpp>

#include <chrono>

#include "loop.hpp"

namespace vc {

void Loop::angles_of(const Vec& q, const Vec* previous, Vec& out) const {
  if (!plant.continuous) { out = q; return; }
  joint_angles(q, cont_iq, cont_flag, previous, out);
}

nb::dict Loop::run(nb::object progress, long max_steps, nb::object stop_check) {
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

  Vec q = q0, v = v0, angles;
  angles_of(q, nullptr, angles);
  law.reset();
  for (Limit& L : limits) L.has_prev = false;
  nb::list events;
  nb::object stop = nb::none();
  std::string status = "completed";
  long every = std::max(1L, n_steps / 100), count = 0, k = 0;
  bool saturated_before = false, warned_manip = false;
  std::vector<bool> warned_joint(nv, false);
  LowPass force_filter, torque_filter;  // the sensor's filters of the force and the torque
  NominalState st;
  TaskDynamics td;
  Reference ref;
  GenInfo ginfo;
  LawInfo linfo;
  // the step's vectors, sized here once and overwritten at every step so that the loop does
  // not allocate: the task wrench (measured, true), the desired motion's row, the wrench of
  // the law, the torques (commanded, applied), the clip flags, the tracking error
  Vec ftm(m), ft(m), Xd(m), Xdd(m), Xddd(m), w(m), tau_cmd(nv), tau(nv), sat(nv), err(m);
  Vec tau0(nv), jbar_tau0(m), null_torque(nv);  // the null-space torque N^T tau0
  Vec dn(m), tp(m);  // a followed surface: the force direction and its point, task rows
  Eigen::Vector3d normal = record_normal;
  auto t0 = std::chrono::steady_clock::now();
  for (k = 0; k < N; ++k) {
    const double t = double(k) * period;
    double depth, fc;  // the plant's contact force, along its local normal
    plant.contact(q, v, depth, fc);
    if (follow) normal = plant.local_normal;
    Eigen::Vector3d fw = Eigen::Vector3d::Zero();
    double fn = fc;  // the true force along the force direction
    if (plant.has_env) {
      fw = fc * -plant.local_normal;  // the plant pushes along its local normal
      if (curved_fixed) fn = -(normal.dot(fw));  // a fixed direction on a curve: its component
    }
    Eigen::Vector3d fwm = fw, twm = Eigen::Vector3d::Zero();  // measured force, torque
    double fnm = fn;
    double orientation_error = NaN;
    if (has_orientation) nominal.R_ref = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(R_d.row(k).data());
    nominal.compute(q, v, st);
    if (!sensor_perfect) {
      Eigen::Vector3d x = fw + bias;
      if (noise_std > 0.0) x += noise_std * noise.row(k).transpose();
      fwm = sensor_filter ? force_filter.step(x, sensor_alpha) : x;
      fnm = plant.has_env ? -(normal.dot(fwm)) : 0.0;
      if (has_rotation) {
        // the true torque about the task frame is zero (a point contact at its origin); a
        // sensor at another frame measures it about its own origin p_s, then the measured
        // wrench is moved back to the task frame (wrench_about of sensing.py)
        Eigen::Vector3d tw = Eigen::Vector3d::Zero(), p_o, p_s;
        if (sensor_elsewhere) {
          p_o = nominal.data.oMf[nominal.fid].translation();
          p_s = nominal.frame_origin(sensor_fid);
          tw = tw + (p_o - p_s).cross(fw);
        }
        tw = tw + torque_bias;
        if (torque_noise_std > 0.0) tw = tw + torque_noise_std * torque_noise.row(k).transpose();
        twm = sensor_filter ? torque_filter.step(tw, sensor_alpha) : tw;
        if (sensor_elsewhere) twm = twm + (p_s - p_o).cross(fwm);
      }
    }
    // the wrench at the task frame: the contact point is its origin, no torque
    for (int i = 0; i < m; ++i) {
      ftm[i] = rows[i] < 3 ? fwm[rows[i]] : twm[rows[i] - 3];
      ft[i] = rows[i] < 3 ? fw[rows[i]] : 0.0;
    }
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
    Xd = X_d.row(k).transpose();
    Xdd = Xdot_d.row(k).transpose();
    Xddd = Xddot_d.row(k).transpose();
    if (follow) {  // (with a generator) task_force_direction of robot/task_frame.py, then the surface
      dn.setZero();
      for (int i = 0; i < m; ++i) if (rows[i] < 3) dn[i] = -normal[rows[i]];
      const double norm = std::sqrt(dn.dot(dn));
      if (!(norm < 1e-9)) {
        dn = dn / norm;
        const Eigen::Vector3d p = nominal.data.oMf[nominal.fid].translation();
        Eigen::Vector3d unused;
        const double signed_distance = plant.solid.distance_and_normal(p, unused) - plant.tool_radius;
        const Eigen::Vector3d point = p - signed_distance * normal;
        tp.setZero();
        for (int i = 0; i < m; ++i) if (rows[i] < 3) tp[i] = point[rows[i]];
        gen.follow_surface(dn, dn.dot(tp));
      }
    }
    if (has_gen) gen.step(t, Xd, Xdd, Xddd, f_d[k], fnm, saturated_before, ref, ginfo);
    else { ref.X = Xd; ref.Xdot = Xdd; ref.Xddot = Xddd; ref.in_contact = false; ref.f_d = 0.0; ref.d = force_direction; }
    task_dynamics(st, sing_threshold, sing_max_damping, td);
    law.wrench(st, td, ref, ftm, fnm, period, linfo, w);
    tau_cmd.noalias() = st.J.transpose() * w;
    if (redundant) {  // tau_cmd + N^T tau0, N^T tau0 = tau0 - J^T (J_bar^T tau0)
      tau0 = st.G;
      if (posture.on) posture.add_torque(nominal.model, tau0, q, v, cont_iq, cont_flag);
      jbar_tau0.noalias() = td.J_bar.transpose() * tau0;
      null_torque.noalias() = st.J.transpose() * jbar_tau0;
      tau_cmd = tau_cmd + (tau0 - null_torque);
    }
    tau = tau_cmd;
    for (const Limit& L : limits) L.apply(tau, period);
    for (Limit& L : limits) L.applied(tau);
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
    err = st.X - ref.X;
    if ((strict_limits && any_sat) || (!std::isnan(max_force) && fc > max_force) ||
        (!std::isnan(max_depth) && depth > max_depth) || std::sqrt(err.dot(err)) > divergence_bound) {
      stop = nb::make_tuple("after_control", k, t, fc);  // fc: the contact force checked
      status = "stopped";
      break;
    }
    if (k == N - 1) break;
    plant.integrate(q, v, tau, t, substeps, k);
    angles_of(q, &angles, angles);  // each angle unwrapped against its own last value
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
double Loop::floor_seconds(long steps) {
  const int evals = plant.euler ? int(substeps) : int(4 * substeps);
  Vec q = q0, v = v0, tau = Vec::Zero(plant.model.nv);
  NominalState st;
  double sink = 0;
  auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) {
    for (int e = 0; e < evals; ++e) sink += plant.bare_evaluation(q, v, tau);
    nominal.compute(q, v, st);
    sink += st.X[0];
  }
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  volatile double kept = sink;  // the calls' results are used: the compiler keeps them
  (void)kept;
  return s;
}

}  // namespace vc
