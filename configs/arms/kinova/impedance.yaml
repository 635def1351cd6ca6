# Kinova on the cylinder (base.yaml): the classic baseline, Cartesian impedance control on the
# nominal model, tracking the same PBAVITG reference (a pure position inner loop: the force
# comes from the generator's reference depth and its integral Phi).
#
# Generator: m_d = 1, b_d = 40, k_d = 400, alpha = 0.002 (Routh bound 0.038).
# Controller: K = 1500 N/m per axis (as for the 5 kg Z1), zeta = 1 on the nominal task
# inertia, force feedforward.
name: "Kinova, cylinder press-and-slide: impedance + PBAVITG"
extends: base.yaml
generator:
  type: pbavitg
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
  contact: {m_d: 1.0, b_d: 40.0, k_d: 400.0}
  alpha: 0.002
controller:
  type: impedance
  stiffness: 1500.0
  damping_ratio: 1.0
  force_feedforward: true
