# The hard case: Example 2's first contact (F_d = 50 N) with the paper's model uncertainty and
# disturbance, a 200 N m actuator, and the generator's Duffing model off by a factor
# (model_low.yaml: 0.7, model_high.yaml: 1.3). Goal for FBAVIC + PBAVITG on both model errors:
# force overshoot <= 5 %, settling into +-2 % of F_d within 0.5 s, steady-state error <= 0.2 %
# of F_d, no saturated sample. docs/reproduction.md reports what is measured.
#
# The entry law that meets it (docs/reproduction.md, the hard case): the tuned PBAVITG set with
# F_d ramped over 0.2 s at contact entry (generator.force_ramp, inherited from the tuned files)
# and FBAVIC's force error in the composite error (Eq. 32).
name: "Hard case: FBAVIC + PBAVITG, 200 N m"
extends: ../tuned/example2_fbavic.yaml
simulation:
  duration: 4.5                 # the first contact phase starts at 0.38 s and ends at 4.85 s
  saturation_tolerance_pct: 0.0  # the goal: no saturated sample
