# Unitree Z1 (example-robot-data `z1`), a light 6-joint arm (4.7 kg), pressing 5 N on a soft
# table and sliding 10 cm along it. Shared base: each scenario file of this folder `extends:`
# it and sets the generator and the controller.
#
# - Robot: the 6 arm joints; the gripper joint is locked closed (robot.locked_joints), so
#   n = 6 > m = 3. Task point: the origin of gripperMover (the jaw, 5 cm beyond the wrist
#   flange), world x, y, z. (The model has two frames named gripperStator, a link and its
#   fixed joint; vicontrol takes the link's.)
# - Nominal model: every link's mass x U(0.8, 1.2), inertia x U(0.8, 1.2), centre of mass
#   moved by N(0, 5 mm) per axis, seeded (seed 11).
# - Surface: the plane z = 0.12 m, outward normal +z (environment below); force along -z.
# - Contact model: Duffing a1 = 300 N/m, a2 = 1e5 N/m^3: 5 N at D = 15.5 mm.
# - Desired motion (minimum jerk, at rest at each waypoint): from 1 cm above the table at
#   x = 0.25 m to 1.5 cm below it in 0.6 s (the contact phase starts at 0.27 s), hold to 1.2 s,
#   slide 10 cm along +x to 3.5 s, hold to 4.5 s. F_d = 5 N.
# - Initial state and posture: example-robot-data's q0 is folded (tool at 5 cm from the base),
#   so both are given: the posture is the elbow-up, jaw-down pose above the middle of the
#   slide (0.30, 0, 0.15), the initial q the inverse kinematics of X_d(0) from it; every joint
#   is at least 0.4 rad inside its limits.
robot:
  urdf: z1
  task_frame: gripperMover
  task_axes: [x, y, z]
  locked_joints: {jointGripper: 0.0}
nominal:
  random: {seed: 11, mass_scale: [0.8, 1.2], com_offset_std: 0.005, inertia_scale: [0.8, 1.2]}
environment:
  surface: {point: [0.0, 0.0, 0.12], normal: [0.0, 0.0, 1.0]}
  model: {type: duffing, a1: 300.0, a2: 1.0e+5}
desired:
  force: 5.0
  motion:
    type: minimum_jerk
    waypoints: [[0.25, 0.0, 0.13], [0.25, 0.0, 0.105], [0.25, 0.0, 0.105], [0.35, 0.0, 0.105],
                [0.35, 0.0, 0.105]]
    times: [0.0, 0.6, 1.2, 3.5, 4.5]
initial:
  q: [0.0, 1.8613, -1.1636, 1.1216, 0.0, 0.0]
controller:
  null_space: {stiffness: 5.0, damping: 0.5, posture: [0.0, 1.8537, -1.2788, 1.049, 0.0, 0.0]}
simulation:
  duration: 4.5
  dt: 0.001
  control_period: 0.001
  integrator: rk4
  divergence_bound: 0.2
  max_force: 50.0
