# Franka Emika Panda (example-robot-data `panda`) pressing 10 N on a soft ball and sliding 6 cm
# over it: the paper's method, FBAVIC driven by PBAVITG, on a curved surface.
#
# - Robot, nominal model, contact model, controller and generator: those of fbavic.yaml on the
#   tilted wall (base.yaml); read the reasons there. Written out whole here (a surface of
#   another type no longer takes a base plane's point and normal, so it could extend
#   base.yaml now: configs/arms/ur5/sphere/base.yaml does).
# - Ball: radius 0.2 m, centred so that its surface touches the wall's point (0.55, 0, 0.40) m
#   with the wall's outward normal n = (-cos 20, 0, sin 20) there: centre = point - 0.2 n.
# - Force direction: fixed for the run (environment.follow_normal: false), -n at the ball's
#   point closest to reference_point (the first waypoint, X_d(0)); the plant's contact acts
#   along the local normal at every step. (The default, follow_normal: true, turns the force
#   direction with the local normal each step; this file shows the fixed one. The recorded
#   force_task is the true force, along the local normal; force_normal, the force regulated,
#   is its component along the fixed direction.)
#   Sliding 6 cm along y tilts the local normal by asin(0.06 / 0.2) = 17 deg from it and moves
#   the surface 9 mm back along n: the generator's force loop follows the surface there.
# - Desired motion (minimum jerk): from 3 cm outside the ball to 2 cm inside it in 0.8 s (the
#   contact phase starts at t = 0.44 s), hold to 1.5 s, slide 6 cm along +y to 4.0 s, hold to
#   5.0 s. F_d = 10 N.
name: "Panda, ball: FBAVIC + PBAVITG"
robot:
  urdf: panda
  task_frame: panda_hand_tcp
  task_axes: [x, y, z]
  locked_joints: {panda_finger_joint1: 0.0, panda_finger_joint2: 0.0}
nominal:
  random: {seed: 7, mass_scale: [0.85, 1.15], com_offset_std: 0.005, inertia_scale: [0.85, 1.15]}
environment:
  surface:
    type: sphere
    centre: [0.737939, 0.0, 0.331596]
    radius: 0.2
    reference_point: [0.52181, 0.0, 0.41026]
  model: {type: duffing, a1: 300.0, a2: 1.0e+5}
  follow_normal: false
desired:
  force: 10.0
  motion:
    type: minimum_jerk
    #            3 cm out, y = 0        2 cm in, y = 0          2 cm in, y = +0.06
    waypoints: [[0.52181, 0.0, 0.41026], [0.56879, 0.0, 0.39316], [0.56879, 0.0, 0.39316],
                [0.56879, 0.06, 0.39316], [0.56879, 0.06, 0.39316]]
    times: [0.0, 0.8, 1.5, 4.0, 5.0]
generator:
  type: pbavitg
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
  contact: {m_d: 1.0, b_d: 20.0, k_d: 25.0}
  alpha: 0.001
controller:
  type: fbavic
  k_s: 500.0
  lambda_free: 10.0
  lambda_contact: 0.02
  lambda_contact_motion: 10.0
  w0: 2.0
  robust: tanh
  robust_width: 0.05
  contact_error: force
  adaptive: {gamma: 100.0, eta: 0.01}
  null_space: {stiffness: 10.0, damping: 2.0}
simulation:
  duration: 5.0
  dt: 0.001
  control_period: 0.001
  integrator: rk4
  divergence_bound: 0.2
  max_force: 100.0
