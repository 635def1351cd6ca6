# Example 1, the fair 2x2: pbavitg on the linear wall (paper parameters). The paper changes the
# generator and the environment at once; this grid separates the two effects.
name: "Example 1 2x2: pbavitg / linear (paper)"
extends: ../example1_pbavitg.yaml
environment:
  model: {type: linear, stiffness: 248.8, damping: 0.0}
generator:
  model: {mass: 2.0, omega0: 0.2, beta0_sq_eps: 0.4}   # PBAVITG keeps its Duffing model on either wall
