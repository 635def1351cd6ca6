# The paper's Example 2 baseline: FBIC, the same fuzzy controller with a constant-impedance
# generator (no adaptation), on the same Duffing wall, F_d = 50 N. The constant contact impedance
# is the paper's printed contact set m_d = b_d = k_d = 1 (the paper gives no other).
name: "Example 2: FBIC (paper parameters)"
extends: base.yaml
desired:
  force: 50.0
generator:
  type: constant
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
  contact: {m_d: 1.0, b_d: 1.0, k_d: 1.0}
controller:
  type: fbic
  contact_error: force
