# Franka Emika Panda (example-robot-data `panda`) pressing a soft, tilted wall in front of it
# while sliding 20 cm along it. Shared base: each scenario file of this folder `extends:` it and
# sets the generator and the controller.
#
# - Robot: the 7 arm joints; the two finger joints are locked closed (robot.locked_joints), so
#   n = 7 > m = 3 and the null-space posture task (controller.null_space) keeps the arm near
#   the example-robot-data "ready" posture q0 = [0, -pi/4, 0, -3 pi/4, 0, pi/2, pi/4].
#   Task point: the origin of panda_hand_tcp (between the fingertips), world x, y, z.
#   Orientation is not a task axis here (pose/ has the 6-D task): the posture task holds it.
# - Nominal model: every link's mass x U(0.85, 1.15), its inertia x U(0.85, 1.15) and its
#   centre of mass moved by N(0, 5 mm) per axis, seeded (seed 7).
# - Wall: the plane through (0.55, 0, 0.40) m tilted 20 deg from vertical about y, top leaning
#   away from the robot; outward normal n = (-cos 20, 0, sin 20). The force direction is -n
#   (into the wall), so the force is controlled on a mix of x and z and y is a pure motion axis.
# - Contact model: Duffing f = a1 D + a2 D^3 with a1 = 300 N/m, a2 = 1e5 N/m^3: a soft foam,
#   10 N at D = 27 mm (local stiffness 520 N/m there).
# - Desired motion (minimum jerk, at rest at each waypoint): from 3 cm in front of the wall
#   (y = -0.1) to 2 cm inside it in 0.8 s (the contact phase starts when X_d crosses the
#   surface, at t = 0.44 s), hold until 1.5 s while the force settles, slide 20 cm along +y
#   to 4.0 s, hold to 5.0 s. F_d = 10 N.
# - Initial state: inverse kinematics from q0 to X_d(0); it converges to
#   q ~ [-0.08, -0.22, -0.09, -2.16, -0.08, 2.16, 0.79] rad, at least 0.9 rad inside every limit.
robot:
  urdf: panda
  task_frame: panda_hand_tcp
  task_axes: [x, y, z]
  locked_joints: {panda_finger_joint1: 0.0, panda_finger_joint2: 0.0}
nominal:
  random: {seed: 7, mass_scale: [0.85, 1.15], com_offset_std: 0.005, inertia_scale: [0.85, 1.15]}
environment:
  surface: {point: [0.55, 0.0, 0.40], normal: [-0.9396926207859084, 0.0, 0.3420201433256687]}
  model: {type: duffing, a1: 300.0, a2: 1.0e+5}
desired:
  force: 10.0
  motion:
    type: minimum_jerk
    #            3 cm out, y = -0.1     2 cm in, y = -0.1       2 cm in, y = +0.1
    waypoints: [[0.52181, -0.1, 0.41026], [0.56879, -0.1, 0.39316], [0.56879, -0.1, 0.39316],
                [0.56879, 0.1, 0.39316], [0.56879, 0.1, 0.39316]]
    times: [0.0, 0.8, 1.5, 4.0, 5.0]
simulation:
  duration: 5.0
  dt: 0.001
  control_period: 0.001
  integrator: rk4
  divergence_bound: 0.2
  max_force: 100.0
