# Kinova on the cylinder with the tool held normal (base.yaml): the classic baseline, Cartesian
# impedance control on the nominal model, tracking the same PBAVITG reference (a pure position
# inner loop: the force comes from the generator's reference depth and its integral Phi).
#
# Generator: m_d = 1, b_d = 40, k_d = 400, alpha = 0.002 (Routh bound 0.038), force_ramp =
# 0.4 s as for FBAVIC (fbavic.yaml says why).
# Controller: K = 1500 N/m on x, y, z (as for the 5 kg Z1) and 50 N m/rad on rx, ry, rz,
# zeta = 1 on the nominal 6-D task inertia, force feedforward. The rotation stiffness follows
# the rule of fbavic.yaml: the damping it brings (2 sqrt(K M_x)) puts the coupled damping
# check at T max eig(M_x^-1 D) = 0.60 at T = 1 ms (FBAVIC: 0.62). Measured on this version:
# the baseline tolerates more, K = 500 N m/rad (about 1.6 by that check) runs with a tenth of
# the orientation error (0.03 deg at most instead of 0.33).
name: "Kinova, cylinder press-and-slide, 6-D pose: impedance + PBAVITG"
extends: base.yaml
generator:
  type: pbavitg
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
  contact: {m_d: 1.0, b_d: 40.0, k_d: 400.0}
  alpha: 0.002
  force_ramp: 0.4
controller:
  type: impedance
  stiffness: [1500.0, 1500.0, 1500.0, 50.0, 50.0, 50.0]
  damping_ratio: 1.0
  force_feedforward: true
