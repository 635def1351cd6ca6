# The hard case with the generator's Duffing model 30 % too soft (a1, a2 times 0.7).
name: "Hard case: generator model x0.7"
extends: base.yaml
generator:
  model_scale: 0.7
