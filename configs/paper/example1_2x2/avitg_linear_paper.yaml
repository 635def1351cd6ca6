# Example 1, the fair 2x2: avitg on the linear wall (paper parameters). The paper changes the
# generator and the environment at once; this grid separates the two effects.
name: "Example 1 2x2: avitg / linear (paper)"
extends: ../example1_avitg.yaml
environment:
  model: {type: linear, stiffness: 248.8, damping: 0.0}

