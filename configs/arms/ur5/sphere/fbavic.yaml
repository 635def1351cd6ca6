# UR5 polishing the ball (base.yaml): FBAVIC driven by PBAVITG, the gains of the table circle
# (../fbavic.yaml).
#
# Generator: the paper's free-space impedance (1, 50, 500); contact impedance m_d = 1,
# b_d = 20, k_d = 25 with alpha = 0.001 (Routh bound 0.0196; Eq. 26 poles -18.7,
# -0.63 +- 0.97j), slow on purpose as for the Panda (configs/arms/panda/fbavic.yaml).
# Controller: k_s = 500 N s/m; Lambda = 10 1/s on the motion axes x, y (free space and in
# contact); lambda_contact = 0.01 m/(N s) on the force direction, a force loop gain
# k_s lambda_contact = 5 N/N (F_d - f = 20 N at the start: a 100 N step, inside the 150 N m
# shoulder limits). Robust term tanh, boundary layer 5 cm/s. FLS: the paper's centres and width
# (the inputs stay within +-0.6).
name: "UR5, ball circle: FBAVIC + PBAVITG"
extends: base.yaml
generator:
  type: pbavitg
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
  contact: {m_d: 1.0, b_d: 20.0, k_d: 25.0}
  alpha: 0.001
controller:
  type: fbavic
  k_s: 500.0
  lambda_free: 10.0
  lambda_contact: 0.01
  lambda_contact_motion: 10.0
  w0: 2.0
  robust: tanh
  robust_width: 0.05
  contact_error: force
  adaptive: {gamma: 100.0, eta: 0.01}
