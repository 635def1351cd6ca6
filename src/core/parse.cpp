// Reading the plain parameters of vicontrol/simulation/compiled_params.py into the loop's
// parts: settings, models, environment, disturbance, sensor, controller and generator.
#include <pinocchio/serialization/model.hpp>

#include "loop.hpp"

namespace vc {

static void load_model(pin::Model& model, const nb::dict& p, const char* key, const Vec& gravity) {
  model.loadFromString(text(p, key));
  model.gravity.linear(gravity.head<3>());
}

// Everything: the settings and both models here, then each section by its reader below.
void Loop::parse(const nb::dict& p) {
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

  if (has(p, "environment")) parse_environment(sub(p, "environment"));
  parse_disturbance(sub(p, "disturbance"));
  parse_sensor(sub(p, "sensor"));
  parse_controller(sub(p, "controller"));
  has_gen = has(p, "generator");
  if (has_gen) parse_generator(sub(p, "generator"));
}

// The surface, its contact law and the tool radius (vicontrol/environment).
void Loop::parse_environment(const nb::dict& e) {
  plant.has_env = true;
  plant.normal = vec(e, "normal").head<3>();
  plant.normal_offset = num(e, "normal_offset");
  plant.tool_radius = num(e, "tool_radius");
  follow = flag(e, "follow");
  record_normal = vec(e, "record_normal").head<3>();
  std::string surface = text(e, "surface");
  Solid& S = plant.solid;
  S.kind = surface == "plane" ? Solid::PLANE : surface == "sphere" ? Solid::SPHERE
         : surface == "cylinder" ? Solid::CYLINDER : surface == "mesh" ? Solid::MESH
         : Solid::BOX;
  curved_fixed = flag(e, "curved_fixed");
  if (S.kind == Solid::MESH) {
    S.mesh = make_mesh(mat(e, "vertices"), mat(e, "faces"), num(e, "gjk_tolerance"),
                       num(e, "epa_tolerance"));
  } else if (S.kind != Solid::PLANE) {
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

// The joint torque disturbance (vicontrol/disturbance.py).
void Loop::parse_disturbance(const nb::dict& dd) {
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

}

// The force sensor: bias, noise drawn beforehand, filter (vicontrol/sensing.py).
void Loop::parse_sensor(const nb::dict& s) {
  sensor_perfect = flag(s, "perfect");
  sensor_elsewhere = has(s, "frame_id");
  if (sensor_elsewhere) sensor_fid = pin::FrameIndex(integer(s, "frame_id"));
  noise_std = num(s, "noise_std");
  bias = vec(s, "bias").head<3>();
  sensor_filter = flag(s, "filter");
  sensor_alpha = num(s, "alpha");
  if (noise_std > 0.0) noise = mat(s, "noise");
  torque_noise_std = num(s, "torque_noise_std");
  torque_bias = vec(s, "torque_bias").head<3>();
  if (torque_noise_std > 0.0) torque_noise = mat(s, "torque_noise");

}

// The task law, the null-space posture and the limits (vicontrol/controllers).
void Loop::parse_controller(const nb::dict& c) {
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

}

// The reference generator and its state at the start (vicontrol/generators).
void Loop::parse_generator(const nb::dict& g) {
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

}  // namespace vc
