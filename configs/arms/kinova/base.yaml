# Kinova Jaco 2 (example-robot-data `kinova`, j2s6s200: 6 joints, three of them continuous)
# pressing 10 N on the side of a soft upright cylinder and sliding 10 cm down along it, with the
# full 6-D pose task: the tool held normal to the cylinder. Shared base: each scenario file of
# this folder `extends:` it and sets the generator and the controller.
#
# - Robot: 6 joints; joints 1, 4 and 6 are continuous (no limits, two configuration entries
#   each: nq = 9, nv = 6). This file gives one angle per joint [rad] in initial.q, as for any
#   arm; plots and CSV show one angle per joint, unwrapped.
# - Task: the pose of j2s6s200_end_effector, axes x, y, z (its origin) and rx, ry, rz (its
#   rotation, world axes, LOCAL_WORLD_ALIGNED). n = m = 6: no redundant joint, no null-space
#   posture. The frame's x axis is the approach axis (example-robot-data puts it 0.16 m out
#   along the last joint's axis, with its z across the gripper).
# - Effort limits of the URDF: 40, 80, 40, 20, 20, 20 N m; velocity limits 0.63 rad/s (joints
#   1-3) and 0.84 rad/s (4-6), hence the modest force, the slow slide and the force ramp of
#   the generators (fbavic.yaml, impedance.yaml).
# - Nominal model: every link's mass x U(0.85, 1.15), inertia x U(0.85, 1.15), centre of mass
#   moved by N(0, 5 mm) per axis, seeded (seed 5).
# - Cylinder: axis vertical through (0, -0.65) m, radius 0.1 m, 0.6 m tall (z from 0.10 to
#   0.70 m); the tool presses on its side facing the arm, the line x = 0, y = -0.55 m, where
#   the outward normal is +y. Contact model: Duffing a1 = 300 N/m, a2 = 1e5 N/m^3 (a soft
#   cover), 10 N at a depth of 26 mm.
# - Force direction: the local normal (environment.follow_normal, the default), every control
#   step at the tool's contact point; reference_point (the first waypoint) gives the direction
#   the run starts from, world -y. Sliding along the cylinder's axis keeps the normal nearly
#   constant on this path: only the tracking error across the axis turns it.
# - Orientation target: `normal`, the approach axis x along -n at the surface point closest to
#   the desired position (world -y on this path), the rotation about it kept from the initial
#   orientation.
# - Desired motion (minimum jerk): from 3 cm in front of the cylinder to 2 cm inside it in
#   0.8 s (the contact phase starts when X_d crosses the surface, t = 0.44 s), hold to 1.5 s,
#   slide 10 cm down (z 0.45 to 0.35 m) to 3.5 s, hold to 4.5 s. F_d = 10 N.
# - Initial state: at rest at the first waypoint (0, -0.52, 0.45) m with the approach axis
#   along -y: q by inverse kinematics of the full pose from the pose
#   [0.0189, 3.1351, 1.2098, 3.1412, 2.9913, 0.0] (the bounded joints 2, 5 near their mid-limit
#   angle pi, the elbow bent; example-robot-data's q0 puts joint 3 outside its limits), turned by
#   the smallest rotation taking its approach axis onto -y. Then joint 6 is set to
#   pi - 0.0020 rad: the wrist is spherical and the tool frame lies on joint 6's axis, so this
#   turns the tool about its approach axis without moving it, and the approach turns joint 6
#   past +pi (at t = 0.2 to 0.4 s, measured on this version): the record shows one continuous
#   angle, no jump of 2 pi.
robot:
  urdf: kinova
  task_frame: j2s6s200_end_effector
  task_axes: [x, y, z, rx, ry, rz]
nominal:
  random: {seed: 5, mass_scale: [0.85, 1.15], com_offset_std: 0.005, inertia_scale: [0.85, 1.15]}
environment:
  surface:
    type: cylinder
    centre: [0.0, -0.65, 0.40]
    axis: [0.0, 0.0, 1.0]
    radius: 0.1
    length: 0.6
    reference_point: [0.0, -0.52, 0.45]
  model: {type: duffing, a1: 300.0, a2: 1.0e+5}
desired:
  force: 10.0
  orientation: {type: normal, approach_axis: x}
  motion:
    type: minimum_jerk
    #            3 cm out              2 cm in               2 cm in, 10 cm down
    waypoints: [[0.0, -0.52, 0.45], [0.0, -0.57, 0.45], [0.0, -0.57, 0.45], [0.0, -0.57, 0.35],
                [0.0, -0.57, 0.35]]
    times: [0.0, 0.8, 1.5, 3.5, 4.5]
initial:
  q: [0.0383, 3.2625, 0.8474, -3.0904, 3.9865, 3.1396]
simulation:
  duration: 4.5
  dt: 0.001
  control_period: 0.001
  integrator: rk4
  divergence_bound: 0.2
  max_force: 60.0
