# Kinova on the cylinder (base.yaml): the paper's method, FBAVIC driven by PBAVITG.
#
# Generator: the paper's free-space impedance (1, 50, 500); contact impedance m_d = 1,
# b_d = 20, k_d = 25 with alpha = 0.001 (Routh bound 0.0196), slow on purpose as for the Panda
# (configs/arms/panda/fbavic.yaml).
# Controller: the task inertia's smallest eigenvalue is 0.34 kg, so k_s = 150 N s/m
# (k_s * period / M_x,min = 0.44, below 0.5). Lambda = 10 1/s on the motion axes x, z;
# lambda_contact = 0.02 m/(N s) on the force direction, a force loop gain of 3 N/N: with 0.05
# (7.5 N/N, as on the Z1) the push at contact entry drives joint 2 past its 0.63 rad/s
# velocity limit and the wrist joint 5 past its 0.84 rad/s.
# Robust term tanh, boundary layer 5 cm/s, w0 = 1 N. FLS: the paper's centres and width.
name: "Kinova, cylinder press-and-slide: FBAVIC + PBAVITG"
extends: base.yaml
generator:
  type: pbavitg
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
  contact: {m_d: 1.0, b_d: 20.0, k_d: 25.0}
  alpha: 0.001
controller:
  type: fbavic
  k_s: 150.0
  lambda_free: 10.0
  lambda_contact: 0.02
  lambda_contact_motion: 10.0
  w0: 1.0
  robust: tanh
  robust_width: 0.05
  contact_error: force
  adaptive: {gamma: 100.0, eta: 0.01}
