# The paper's Example 1 baseline: AVITG (Duan et al. 2018: zero stiffness along the force, only
# the damping adapts) on a "traditional spring" wall, F_d = 5 N.
#
# The paper does not give the spring's stiffness. Choice: the Duffing wall's secant stiffness at
# F_d, 5 N / 20.1 mm = 248.8 N/m, so that both walls hold 5 N at the same depth. No damping.
# AVITG's contact parameters: m_d = b_d = 1 (the paper's contact set) and sigma = 0.0009 (the
# paper's alpha; its Routh bound is the same, 0.000999).
name: "Example 1: AVITG on a linear spring (paper parameters)"
extends: base.yaml
environment:
  model: {type: linear, stiffness: 248.8, damping: 0.0}
desired:
  force: 5.0
generator:
  type: avitg
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
  contact: {m_d: 1.0, b_d: 1.0}
  sigma: 0.0009
controller:
  contact_error: position
  lambda_contact_motion: 2.0
