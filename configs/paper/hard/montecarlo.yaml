# The hard case under a Monte Carlo of the wall and the nominal model. Run with
#   vicontrol sweep configs/paper/hard/montecarlo.yaml --monte-carlo 100 --seed 1
# Each sample draws the Duffing coefficients a1, a2 within +-30 % of the paper's (the generator
# keeps the paper's model, so this is its model error), an error of the generator's model of the
# wall position (normal, 3 mm standard deviation: the wall stays at x_e = 1 m, the generator
# believes it at 1 m + surface_error) and a further perturbation of the nominal model.
name: "Hard case: Monte Carlo"
extends: base.yaml
nominal:
  random: {seed: 0, mass_scale: [0.9, 1.1], com_offset_std: 0.01, inertia_scale: [0.9, 1.1]}
generator:
  model: {mass: 2.0, omega0: 0.2, beta0_sq_eps: 0.4}
sweep:
  monte_carlo:
    environment.model.a1: {dist: uniform, low: 5.6, high: 10.4}
    environment.model.a2: {dist: uniform, low: 4.2e+5, high: 7.8e+5}
    generator.surface_error: {dist: normal, mean: 0.0, std: 0.003}
    nominal.random.seed: {dist: integers, low: 0, high: 1000000}
