# Universal Robots UR5 (example-robot-data `ur5`) pressing down on a soft horizontal surface
# while drawing a circle on it. Shared base: each scenario file of this folder `extends:` it and
# sets the generator and the controller.
#
# - Robot: 6 joints, task point the origin of tool0, world x, y, z (n = 6 > m = 3: the
#   null-space posture task holds the tool orientation, which is not a task axis).
# - Nominal model: every link's mass x U(0.85, 1.15), inertia x U(0.85, 1.15), centre of mass
#   moved by N(0, 7 mm) per axis, seeded (seed 3).
# - Surface: the plane z = 0.10 m, outward normal +z (the environment is below it): the force
#   direction is -z, and x, y are the motion axes.
# - Contact model: Duffing f = a1 D + a2 D^3 with a1 = 500 N/m, a2 = 2e5 N/m^3 (a soft mat):
#   20 N at D = 30 mm (local stiffness 1040 N/m there).
# - Desired motion: a circle of radius 8 cm centred on (0.45, 0.10) m, 1.5 rad/s (12 cm/s,
#   one turn in 4.2 s), at the constant height z = 0.08 m, 2 cm below the surface, so the
#   generator's contact phase (d . X_d >= x_e) is on from t = 0. F_d = 20 N.
# - Initial state: the tool 1 mm above the surface at the circle's start (0.53, 0.10, 0.101),
#   wrist down, elbow up: q by inverse kinematics from the usual "tool down" pose
#   [0, -pi/2, pi/2, -pi/2, -pi/2, 0] (example-robot-data's q0 is the stretched zero pose,
#   a singular one, so initial.q and the null-space posture are given here).
# - Null-space posture: the same arm pose with the tool above the circle's centre.
robot:
  urdf: ur5
  task_frame: tool0
  task_axes: [x, y, z]
nominal:
  random: {seed: 3, mass_scale: [0.85, 1.15], com_offset_std: 0.007, inertia_scale: [0.85, 1.15]}
environment:
  surface: {point: [0.0, 0.0, 0.10], normal: [0.0, 0.0, 1.0]}
  model: {type: duffing, a1: 500.0, a2: 2.0e+5}
desired:
  force: 20.0
  motion:
    type: sinusoid
    amplitude: [0.08, 0.08, 0.0]
    omega: 1.5
    phase: [1.5707963267948966, 0.0, 0.0]
    offset: [0.45, 0.10, 0.08]
initial:
  q: [-0.0196, -1.096, 1.7657, -1.5951, -1.5563, 0.0]
controller:
  null_space: {stiffness: 10.0, damping: 2.0, posture: [-0.0203, -1.2566, 1.9431, -1.507, -1.5712, 0.0]}
simulation:
  duration: 5.0
  dt: 0.001
  control_period: 0.001
  integrator: rk4
  divergence_bound: 0.2
  max_force: 150.0
