# Example 1, PBAVITG with the tuned contact impedance (1, 40, 400, alpha = 0.02).
name: "Example 1: PBAVITG (tuned)"
extends: ../example1_pbavitg.yaml
generator:
  contact: {m_d: 1.0, b_d: 40.0, k_d: 400.0}
  alpha: 0.02
