# UR5 polishing the ball with the tool held normal (base.yaml): the classic baseline, Cartesian
# impedance control on the nominal model, tracking the same PBAVITG reference (a pure position
# inner loop: the force comes from the generator's reference depth and its integral Phi).
#
# Generator: m_d = 1, b_d = 40, k_d = 400, alpha = 0.002 (Routh bound 0.038).
# Controller: K = 3000 N/m on x, y, z (as on the table, ../impedance.yaml) and 250 N m/rad on
# rx, ry, rz, zeta = 1 on the nominal 6-D task inertia, force feedforward. The rotation
# stiffness follows the rule of fbavic.yaml: the damping it brings (2 sqrt(K M_x)) puts the
# coupled damping check at T max eig(M_x^-1 D) = 0.66 at T = 1 ms (FBAVIC: 0.64). Measured on
# this version: K = 3000 on the rotation axes too (2.3 by that check) chatters the last wrist
# joint at its torque limit 78 % of the run.
name: "UR5, ball polishing, 6-D pose: impedance + PBAVITG"
extends: base.yaml
generator:
  type: pbavitg
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
  contact: {m_d: 1.0, b_d: 40.0, k_d: 400.0}
  alpha: 0.002
controller:
  type: impedance
  stiffness: [3000.0, 3000.0, 3000.0, 250.0, 250.0, 250.0]
  damping_ratio: 1.0
  force_feedforward: true
