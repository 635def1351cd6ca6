# Universal Robots UR5 (example-robot-data `ur5`) polishing a soft ball with the full 6-D pose
# task: the tool presses 20 N on the ball, follows a circle of radius 8 cm around its top and is
# held normal to the surface all the way round. Shared base: each scenario file of this folder
# `extends:` it and sets the generator and the controller. It extends the table scenarios' base
# (../base.yaml: robot, nominal model, contact model, simulation settings, 5 s) and switches the
# surface to a sphere (the base plane's point and normal do not carry over: a surface without
# `type:` is a plane, and a new type keeps only its own keys).
#
# - Task: the pose of tool0, axes x, y, z (its origin) and rx, ry, rz (its rotation, world axes,
#   LOCAL_WORLD_ALIGNED). n = m = 6: no redundant joint, so the null-space posture of
#   ../base.yaml has nothing to act on (the controller drops it).
# - Ball: radius 0.2 m, centred at (0.45, 0.10, -0.10) m, its top at (0.45, 0.10, 0.10) m (the
#   table's height in ../base.yaml). Contact model as on the table: Duffing a1 = 500 N/m,
#   a2 = 2e5 N/m^3, 20 N at a depth of 30 mm.
# - Force direction: the local normal (environment.follow_normal, the default): every control
#   step the generator and the controller press along -n at the tool's contact point, and the
#   rest of the translation is motion on the tangent plane there. reference_point (the top of
#   the ball) gives only the direction the run starts from, world -z.
# - Orientation target: `normal`, tool0's z axis (out of the flange) along -n at the surface
#   point closest to the desired position, the rotation about the normal kept from the initial
#   orientation. On the circle the normal is tilted by asin(0.08 / 0.17) = 28.1 deg from +z and
#   turns once round the vertical per turn, so the wrist follows a cone.
# - Desired motion (type circle): radius 8 cm around the vertical through the top, in the plane
#   z = 0.05 m, on the sphere of radius 0.17 m about the ball's centre (0.08^2 + 0.15^2 = 0.17^2),
#   3 cm inside the ball where the tool sits at 20 N, so the position error on the tangent plane
#   is the tracking error alone and the contact phase (d . X_d >= x_e) is on from t = 0. At rest
#   at its start point (phase 0: +x of the centre) until t = 0.8 s while the force builds up,
#   the angular speed then rising to 2 rad/s over 0.8 s (minimum jerk), 16 cm/s on the circle,
#   1.1 turns by 5 s. F_d = 20 N.
# - Initial state: the tool 1 mm outside the ball on the radial line through the circle's start
#   point, (0.544588, 0.10, 0.077353) m, tool0's z along -n there: q by inverse kinematics of the
#   full pose from the usual "tool down" pose [0, -pi/2, pi/2, -pi/2, -pi/2, 0], turned by the
#   smallest rotation from straight down to -n.
extends: ../base.yaml
robot:
  task_axes: [x, y, z, rx, ry, rz]
environment:
  surface:
    type: sphere
    centre: [0.45, 0.10, -0.10]
    radius: 0.2
    reference_point: [0.45, 0.10, 0.10]
desired:
  force: 20.0
  orientation: {type: normal, approach_axis: z}
  motion:
    type: circle
    centre: [0.45, 0.10, 0.05]
    radius: 0.08
    normal: [0.0, 0.0, 1.0]
    omega: 2.0
    phase: 0.0
    start: 0.8
    ramp: 0.8
initial:
  q: [-0.0157, -1.0572, 1.7984, -1.822, -1.5782, -0.0139]
