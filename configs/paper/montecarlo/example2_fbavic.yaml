# Monte Carlo over Example 2 (FBAVIC, paper parameters): how robust is the result to the wall and
# to the nominal model? Run with
#   vicontrol sweep configs/paper/montecarlo/example2_fbavic.yaml --monte-carlo 100 --seed 1
# Each sample draws, independently (seeded by the sweep seed, the sample index and the key):
# - the Duffing coefficients a1, a2 within +-30 % of the paper's (m = 2 kg: 8 N/m, 6e5 N/m^3);
# - the wall position, x_e = 1 m with a 3 mm standard deviation. The generator's model of the
#   wall position is the true one plus generator.surface_error (0 here), so the generator is told
#   where each sample's wall is: this samples the geometry, not a model error (the hard case's
#   Monte Carlo, configs/paper/hard/montecarlo.yaml, samples surface_error for that);
# - a further random perturbation of the nominal model around the paper's nominal (mass and
#   inertia factors in [0.9, 1.1], centre-of-mass offsets with a 1 cm standard deviation).
name: "Example 2: FBAVIC, Monte Carlo"
extends: ../example2_fbavic.yaml
nominal:
  random: {seed: 0, mass_scale: [0.9, 1.1], com_offset_std: 0.01, inertia_scale: [0.9, 1.1]}
generator:
  model: {mass: 2.0, omega0: 0.2, beta0_sq_eps: 0.4}   # the generator's model stays the paper's
sweep:
  monte_carlo:
    environment.model.a1: {dist: uniform, low: 5.6, high: 10.4}
    environment.model.a2: {dist: uniform, low: 4.2e+5, high: 7.8e+5}
    environment.surface.point: {dist: normal, mean: [1.0, 0.0, 0.0], std: [0.003, 0.0, 0.0]}
    nominal.random.seed: {dist: integers, low: 0, high: 1000000}
