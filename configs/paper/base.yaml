# Shared base of the paper's simulation study (Sec. 4): the two-link arm, its nominal model, the
# Duffing wall, the desired path, the disturbance and the time settings. Each example file
# `extends:` this one and sets the generator, the controller and F_d.
#
# Choices the paper leaves open, stated here once:
# - m in Eq. (5), "the mass of the rigid manipulator": 2 kg (m1 + m2 of the true arm).
#   With omega0 = 0.2 and beta0^2 eps = 0.4 and the paper's centimetre scaling this gives
#   a1 = 8 N/m and a2 = 6e5 N/m^3; at 5 N the wall is 20.1 mm deep (local stiffness 732 N/m),
#   at 50 N 43.6 mm (3426 N/m).
# - The wall is the plane x = 1 m with its normal -x (the environment lies at x > 1).
# - The nominal model keeps the true kinematics and moves the point masses (robots/two_link_paper.yaml).
# - eta of Eq. (41), not given: 0.01. The rule base, not given: the full grid (125 rules per axis).
# - Integration: RK4 at dt = 1 ms, controller period lambda = 1 ms (the paper's lambda).
# - The actuator: 200 N m and 20 rad/s per joint (robots/two_link_paper.urdf). The printed path
#   leaves the 2 m reach for t = 8.5-11 s, in free space; there the torque saturates, about 2.24 %
#   of a 20 s run whatever the controller. The tolerance below admits that window and no more
#   (a run saturated 0.3 % of the time elsewhere ends completed_degraded); see
#   docs/paper-realisation.md, departures.
extends: ../../robots/two_link_paper.yaml
environment:
  surface: {point: [1.0, 0.0, 0.0], normal: [-1.0, 0.0, 0.0]}
  model: {type: duffing, mass: 2.0, omega0: 0.2, beta0_sq_eps: 0.4}
desired:
  # X_d(t) = [1.6 sin(0.4 t + pi/6), 1.6 sin(0.4 t + pi/3)] m
  motion: {type: sinusoid, amplitude: [1.6, 1.6], omega: 0.4, phase: [0.5235987755982988, 1.0471975511965976]}
disturbance: {type: paper, amplitude: 2.0, frequency: 2.0}   # tau_d = [-2 cos 2t, 2 sin 2t] N m
controller:
  type: fbavic
  k_s: 500.0              # K_s = 500 I
  w0: 2.0                 # varpi_0 = 2 I
  lambda_free: 2.0        # Lambda = 2 I in free space
  lambda_contact: 0.1     # Lambda = 0.1 I in contact
  robust: sign            # Eq. (40) as printed
  adaptive: {gamma: 100.0, eta: 0.01}
  fls: {rule_base: grid}  # Step 2: five Gaussians, centres -pi/6..pi/6, width pi/24
simulation:
  saturation_tolerance_pct: 2.5   # the printed path's out-of-reach window (2.24 %) + 0.26 %
  duration: 20.0
  dt: 0.001
  control_period: 0.001
  integrator: rk4
