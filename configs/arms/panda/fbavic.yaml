# Panda on the tilted wall (base.yaml): the paper's method, FBAVIC driven by PBAVITG.
#
# Generator: the paper's free-space impedance (1, 50, 500). Contact impedance m_d = 1,
# b_d = 20, k_d = 25 with alpha = 0.001 (Routh bound of Eq. 27: 0.0196; Eq. 26 poles -18.7 and
# -0.63 +- 0.97j). A slow generator on purpose: in contact FBAVIC already drives the force
# through Lambda e* = lambda_contact (F_d - f) (Eq. 32), and a fast generator adds its own
# reference velocity on top, which overshoots (1, 40, 400 with alpha 0.005 gave ~28 %). The
# generator's Duffing model is the wall's.
# Controller: k_s = 500 N s/m on every axis. Lambda = 10 1/s on the motion axes (free space and
# in contact, the paper's 2 and 0.1 are too soft for millimetre tracking). lambda_contact =
# 0.02 m/(N s) on the force direction: the force loop gain k_s lambda_contact = 10 N/N; the
# paper's 0.1 puts a 500 N step on the wrist when contact starts (F_d - f = 10 N) and saturates.
# Robust term tanh with a 5 cm/s boundary layer (sign chatters on the light wrist joints).
# FLS: the paper's five centres -pi/6..pi/6 (width pi/24) are kept: the inputs stay within
# +-0.6 (positions within 0.6 m of the base, velocities and Lambda e* below 0.5), and beyond
# the last centre the basis saturates on the edge rule, which is harmless.
# Null space: 10 N m/rad, 2 N m s/rad towards q0 (see base.yaml).
name: "Panda, tilted wall: FBAVIC + PBAVITG"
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
  lambda_contact: 0.02
  lambda_contact_motion: 10.0
  w0: 2.0
  robust: tanh
  robust_width: 0.05
  contact_error: force
  adaptive: {gamma: 100.0, eta: 0.01}
  null_space: {stiffness: 10.0, damping: 2.0}
