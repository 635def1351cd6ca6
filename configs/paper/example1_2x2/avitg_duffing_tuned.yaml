# Example 1, the fair 2x2: avitg on the duffing wall (tuned parameters). The paper changes the
# generator and the environment at once; this grid separates the two effects.
name: "Example 1 2x2: avitg / duffing (tuned)"
extends: ../tuned/example1_avitg.yaml
environment:
  model: {type: duffing, mass: 2.0, omega0: 0.2, beta0_sq_eps: 0.4}

