# UR5 polishing the ball (base.yaml): the classic baseline, Cartesian impedance
# control on the nominal model, tracking the same PBAVITG reference (a pure position inner loop:
# the force comes from the generator's reference depth and its integral Phi).
#
# Generator: m_d = 1, b_d = 40, k_d = 400, alpha = 0.002 (Routh bound 0.038).
# Controller: K = 3000 N/m per axis, zeta = 1 on the nominal task inertia, force feedforward.
name: "UR5, ball circle: impedance + PBAVITG"
extends: base.yaml
generator:
  type: pbavitg
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
  contact: {m_d: 1.0, b_d: 40.0, k_d: 400.0}
  alpha: 0.002
controller:
  type: impedance
  stiffness: 3000.0
  damping_ratio: 1.0
  force_feedforward: true
