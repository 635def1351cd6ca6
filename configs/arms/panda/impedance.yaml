# Panda on the tilted wall (base.yaml): the classic baseline, Cartesian impedance control on the
# nominal model (controller.type impedance) tracking the same PBAVITG reference as fbavic.yaml.
#
# Here the inner loop is a pure position loop: the force comes only from the generator's
# reference depth x_r = x_e + D(f_r) and its integral Phi of the measured force error.
# Generator: contact impedance m_d = 1, b_d = 40, k_d = 400 with alpha = 0.002 (Routh bound
# 0.038; Eq. 26 poles -25.7, -11.7, -2.7), a faster set than fbavic.yaml's since nothing else
# drives the force.
# Controller: K = 3000 N/m per axis, critically damped on the nominal task inertia (zeta = 1),
# measured-force feedforward, the same null-space posture task.
name: "Panda, tilted wall: impedance + PBAVITG"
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
  null_space: {stiffness: 10.0, damping: 2.0}
