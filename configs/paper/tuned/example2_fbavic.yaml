# Example 2, FBAVIC with a tuned PBAVITG contact impedance that respects the Routh bound of
# Eq. (27) and settles: m_d = 1, b_d = 40, k_d = 400, alpha = 0.02 (bound 0.0385).
# Eq. (26) poles: -35.1 and -2.45 +- 14.9j (damping ratio 0.16 of the slow pair).
name: "Example 2: FBAVIC (tuned)"
extends: ../example2_fbavic.yaml
generator:
  contact: {m_d: 1.0, b_d: 40.0, k_d: 400.0}
  alpha: 0.02
