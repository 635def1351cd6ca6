# Z1 press-and-slide (base.yaml): FBAVIC driven by PBAVITG.
#
# Gains scaled to the light arm (task inertia ~1 kg): k_s = 300 N s/m, Lambda = 10 1/s on the
# motion axes, lambda_contact = 0.05 m/(N s) (force loop gain k_s lambda_contact = 15 N/N),
# robust gain w0 = 1 N with a tanh boundary layer of 5 cm/s. The generator's contact impedance
# is the slow set of the Panda and UR5 scenarios (1, 20, 25, alpha = 0.001). FLS: the paper's
# centres and width.
name: "Z1, table press-and-slide: FBAVIC + PBAVITG"
extends: base.yaml
generator:
  type: pbavitg
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
  contact: {m_d: 1.0, b_d: 20.0, k_d: 25.0}
  alpha: 0.001
controller:
  type: fbavic
  k_s: 300.0
  lambda_free: 10.0
  lambda_contact: 0.05
  lambda_contact_motion: 10.0
  w0: 1.0
  robust: tanh
  robust_width: 0.05
  contact_error: force
  adaptive: {gamma: 100.0, eta: 0.01}
