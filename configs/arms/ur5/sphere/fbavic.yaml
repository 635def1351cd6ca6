# UR5 polishing the ball with the tool held normal (base.yaml): FBAVIC driven by PBAVITG, the
# gains of the table circle (../fbavic.yaml) on the translational axes.
#
# Generator: the paper's free-space impedance (1, 50, 500); contact impedance m_d = 1,
# b_d = 20, k_d = 25 with alpha = 0.001 (Routh bound 0.0196; Eq. 26 poles -18.7,
# -0.63 +- 0.97j), slow on purpose as for the Panda (configs/arms/panda/fbavic.yaml).
# Controller: k_s = 500 N s/m on x, y, z; Lambda = 10 1/s on the motion directions (the
# tangent plane and the rotation axes, free space and contact); lambda_contact = 0.01 m/(N s)
# along the local normal, a force loop gain k_s lambda_contact = 5 N/N (F_d - f = 20 N at the
# start: a 100 N step, inside the 150 N m shoulder limits). Robust term tanh, boundary layer
# 5 cm/s (rad/s on rx, ry, rz), w0 = 2 N on x, y, z. FLS: the paper's centres and width, one
# column of Theta per axis.
# Rotation axes: the wrist's task inertia is small (smallest eigenvalue of the nominal 6-D M_x
# 0.0156 kg m^2 at the initial posture), so k_s = 10 N m s/rad and w0 = 0.2 N m there: the
# coupled damping check (vicontrol/checks.py) gives T max eig(M_x^-1 D) = 0.64 at T = 1 ms, the
# margin of the Panda's 6-D scenarios (configs/arms/panda/pose: 0.66 and 0.60); the impedance
# baseline (impedance.yaml) is set to the same margin. Measured on this version: k_s = 25 still
# runs (0.09 deg orientation error at most), 40 (2.6 by that check) saturates the last wrist
# joint 90 % of the run.
name: "UR5, ball polishing, 6-D pose: FBAVIC + PBAVITG"
extends: base.yaml
generator:
  type: pbavitg
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
  contact: {m_d: 1.0, b_d: 20.0, k_d: 25.0}
  alpha: 0.001
controller:
  type: fbavic
  k_s: [500.0, 500.0, 500.0, 10.0, 10.0, 10.0]
  lambda_free: 10.0
  lambda_contact: 0.01
  lambda_contact_motion: 10.0
  w0: [2.0, 2.0, 2.0, 0.2, 0.2, 0.2]
  robust: tanh
  robust_width: 0.05
  contact_error: force
  adaptive: {gamma: 100.0, eta: 0.01}
