# Example 2, FBIC with the same tuned contact impedance as the tuned FBAVIC (1, 60, 900), so the
# two differ only in the generator's adaptation and force model.
name: "Example 2: FBIC (tuned)"
extends: ../example2_fbic.yaml
generator:
  force_ramp: 0.2       # F_d rises over 0.2 s at each contact entry (minimum jerk): a departure
  contact: {m_d: 1.0, b_d: 60.0, k_d: 900.0}
