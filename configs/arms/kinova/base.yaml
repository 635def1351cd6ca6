# Kinova Jaco 2 (example-robot-data `kinova`, j2s6s200: 6 joints, three of them continuous)
# pressing 10 N on the side of a soft upright cylinder and sliding 10 cm down along it. Shared
# base: each scenario file of this folder `extends:` it and sets the generator and the
# controller.
#
# - Robot: 6 joints; joints 1, 4 and 6 are continuous (no limits, two configuration entries
#   each: nq = 9, nv = 6). This file gives one angle per joint [rad] in initial.q and
#   null_space.posture, as for any arm; plots and CSV show one angle per joint, unwrapped.
#   Task point: the origin of j2s6s200_end_effector, world x, y, z (n = 6 > m = 3).
# - Effort limits of the URDF: 40, 80, 40, 20, 20, 20 N m; velocity limits 0.63 rad/s (joints
#   1-3) and 0.84 rad/s (4-6), hence the modest force and the slow slide.
# - Reference posture: example-robot-data's q0 puts joint 3 at -1.57 rad, outside its own
#   limits [0.33, 5.95]: it is used neither as posture nor as the seed of inverse kinematics.
#   The seed is the mid-limit angle pi of the bounded joints 2 and 5 with the elbow (joint 3)
#   bent to pi/2 (its mid-limit angle pi is the stretched, upright, singular pose), continuous
#   joints 1, 6 at 0 and joint 4 at pi.
# - Nominal model: every link's mass x U(0.85, 1.15), inertia x U(0.85, 1.15), centre of mass
#   moved by N(0, 5 mm) per axis, seeded (seed 5).
# - Cylinder: axis vertical through (0, -0.65) m, radius 0.1 m, 0.6 m tall (z from 0.10 to
#   0.70 m); the tool presses on its side facing the arm, the line x = 0, y = -0.55 m, where
#   the outward normal is +y. Contact model: Duffing a1 = 300 N/m, a2 = 1e5 N/m^3 (a soft
#   cover), 10 N at a depth of 26 mm.
# - Force direction: fixed for the run, -n at the cylinder's point closest to reference_point
#   (the first waypoint): world -y; x and z are the motion axes. Sliding along the cylinder's
#   axis keeps the local normal equal to it, so the fixed direction holds on this path up to
#   the tracking error across the axis (0.4 deg measured); a path around the cylinder would need
#   the per-step normals that come with the 6-D task.
# - Desired motion (minimum jerk): from 3 cm in front of the cylinder to 2 cm inside it in
#   0.8 s (the contact phase starts at t = 0.48 s), hold to 1.5 s, slide 10 cm down (z 0.45 to
#   0.35 m) to 3.5 s, hold to 4.5 s. F_d = 10 N.
# - Initial state: at rest at the first waypoint (0, -0.52, 0.45) m, q by inverse kinematics
#   from the seed above.
# - Null-space posture: the inverse-kinematics pose at the middle of the slide, with the
#   forearm's continuous joint 4 turned to 3.30 rad: starting at 3.14 rad it turns past +pi in
#   the run (the record shows one continuous angle, no jump of 2 pi).
robot:
  urdf: kinova
  task_frame: j2s6s200_end_effector
  task_axes: [x, y, z]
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
  motion:
    type: minimum_jerk
    #            3 cm out              2 cm in               2 cm in, 10 cm down
    waypoints: [[0.0, -0.52, 0.45], [0.0, -0.57, 0.45], [0.0, -0.57, 0.45], [0.0, -0.57, 0.35],
                [0.0, -0.57, 0.35]]
    times: [0.0, 0.8, 1.5, 3.5, 4.5]
initial:
  q: [0.0189, 3.1351, 1.2098, 3.1412, 2.9913, 0.0]
controller:
  null_space: {stiffness: 1.0, damping: 0.1, posture: [0.0179, 3.2654, 1.2391, 3.22, 3.0125, 0.0]}
simulation:
  duration: 4.5
  dt: 0.001
  control_period: 0.001
  integrator: rk4
  divergence_bound: 0.2
  max_force: 60.0
