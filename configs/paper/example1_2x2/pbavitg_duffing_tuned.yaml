# Example 1, the fair 2x2: pbavitg on the duffing wall (tuned parameters). The paper changes the
# generator and the environment at once; this grid separates the two effects.
name: "Example 1 2x2: pbavitg / duffing (tuned)"
extends: ../tuned/example1_pbavitg.yaml
environment:
  model: {type: duffing, mass: 2.0, omega0: 0.2, beta0_sq_eps: 0.4}
# PBAVITG's model is this wall's (its default; the linear cells give it this Duffing model
# explicitly): this cell is the Example 1 scenario it extends, under the 2x2's name.
