# The hard case with the generator's Duffing model 30 % too stiff (a1, a2 times 1.3).
name: "Hard case: generator model x1.3"
extends: base.yaml
generator:
  model_scale: 1.3
