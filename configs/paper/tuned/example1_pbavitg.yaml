# Example 1, PBAVITG with the tuned contact impedance (1, 60, 900, alpha = 0.005; bound 0.0566),
# the same set as configs/paper/tuned/example2_fbavic.yaml.
name: "Example 1: PBAVITG (tuned)"
extends: ../example1_pbavitg.yaml
generator:
  force_ramp: 0.2       # F_d rises over 0.2 s at each contact entry (minimum jerk): a departure
  contact: {m_d: 1.0, b_d: 60.0, k_d: 900.0}
  alpha: 0.005
