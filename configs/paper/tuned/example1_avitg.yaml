# Example 1, AVITG with tuned contact parameters m_d = 1, b_d = 40, sigma = 0.02 (bound 0.0385):
# the same m_d, b_d and integral gain as the tuned PBAVITG, so neither baseline is handicapped.
name: "Example 1: AVITG on a linear spring (tuned)"
extends: ../example1_avitg.yaml
generator:
  contact: {m_d: 1.0, b_d: 40.0}
  sigma: 0.02
