# The paper's Example 2, its proposed method: FBAVIC (Eqs. 30-41) driven by PBAVITG (Eqs. 14-18)
# on the Duffing wall, F_d = 50 N, with the paper's printed parameters (Sec. 4.1 Steps 1-3).
# This is vicontrol's default run (`vicontrol run` with no scenario).
#
# The printed contact impedance m_d = b_d = k_d = 1 with alpha = 0.0009 respects the Routh bound
# of Eq. (27) (0.000999) but leaves the generator almost undamped (Eq. 26 poles -0.948 and
# -0.026 +- 0.974j): see configs/paper/tuned/ for a parameter set that settles.
name: "Example 2: FBAVIC (paper parameters)"
extends: base.yaml
desired:
  force: 50.0
generator:
  type: pbavitg
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
  contact: {m_d: 1.0, b_d: 1.0, k_d: 1.0}
  alpha: 0.0009
controller:
  contact_error: force    # Eq. (32): e* = force error in contact
