# Example 1, AVITG with tuned contact parameters m_d = 1, b_d = 30, sigma = 0.002 (Routh bound
# 0.0291; poles on the spring -17.3, -9.72, -2.96), chosen like the tuned PBAVITG set for a
# settling response without much overshoot on its own nominal environment (the 248.8 N/m
# spring): with an ideal inner loop it overshoots 26 % and settles into +-5 % in 1.1 s (PBAVITG tuned, on its Duffing wall: 24 %, 0.47 s).
name: "Example 1: AVITG on a linear spring (tuned)"
extends: ../example1_avitg.yaml
generator:
  force_ramp: 0.2       # F_d rises over 0.2 s at each contact entry (minimum jerk): a departure
  contact: {m_d: 1.0, b_d: 30.0}
  sigma: 0.002
