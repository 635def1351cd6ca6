# The paper's Example 1, its proposed generator: PBAVITG on the Duffing wall, F_d = 5 N, with the
# paper's printed parameters.
#
# Example 1 compares reference generators. So that the generator, not the controller, sets the
# force, the fuzzy controller tracks the reference position on every axis in contact
# (contact_error: position), the inner position loop of a position-based impedance scheme
# ("PBAVITG consists of an internal position control loop and an external force control loop",
# Sec. 3.1). With contact_error: force the controller's own force feedback would hide the
# generator (compare configs/paper/example2_*.yaml).
name: "Example 1: PBAVITG (paper parameters)"
extends: base.yaml
desired:
  force: 5.0
generator:
  type: pbavitg
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
  contact: {m_d: 1.0, b_d: 1.0, k_d: 1.0}
  alpha: 0.0009
controller:
  contact_error: position
  lambda_contact_motion: 2.0   # keep position tracking on y in contact
