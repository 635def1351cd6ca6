# Example 2, FBAVIC with a tuned PBAVITG contact impedance that respects the Routh bound of
# Eq. (27) and settles: m_d = 1, b_d = 60, k_d = 900 (critically damped force impedance),
# alpha = 0.005 (bound 0.0566). Eq. (26) poles: -40.7 and -9.64 +- 4.20j (damping ratio 0.92).
# With an ideal inner loop on the exact Duffing
# model this set overshoots 24 % (the force integrator Phi winds up while the force rises from
# 0) and settles into +-5 % in 0.47 s; with the model 30 % off and x_e 3 mm off, 0 % and 0.71 s.
name: "Example 2: FBAVIC (tuned)"
extends: ../example2_fbavic.yaml
generator:
  force_ramp: 0.2       # F_d rises over 0.2 s at each contact entry (minimum jerk): a departure
  contact: {m_d: 1.0, b_d: 60.0, k_d: 900.0}
  alpha: 0.005
