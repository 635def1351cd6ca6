# Franka Emika Panda (example-robot-data `panda`) with the full 6-D pose task: pressing 10 N on
# a soft, tilted table with its tool held normal to it while sliding 20 cm. Shared base:
# fbavic.yaml and impedance.yaml here `extends:` the 3-axis file of the same name in the folder
# above (robot, nominal model, contact model, generator, controller, simulation) and this file.
#
# - Task: the pose of panda_hand_tcp, axes x, y, z (its origin) and rx, ry, rz (its rotation,
#   world axes, LOCAL_WORLD_ALIGNED). n = 7 > m = 6: the null-space posture task of the
#   controller takes the one redundant degree of freedom (the elbow) towards the "ready" q0.
# - Table: the plane through (0.5, 0, 0.3) m tilted 20 deg about y, rising away from the
#   robot; outward normal n = (-sin 20, 0, cos 20). (A table rather than the wall of
#   ../base.yaml: the tool held normal to that wall points almost horizontally forward, which
#   puts panda_joint6 within 0.06 rad of its limit along the slide; normal to this table it
#   points 20 deg off straight down, close to the ready posture.)
# - Orientation target: `normal`, the tool's approach axis z (out of the fingers) along -n,
#   into the table; the rotation about the normal kept from q0 (tool pointing down): the
#   smallest rotation turning the tool's z from straight down to -n, 20 deg about world y.
#   On a plane one rotation for the whole run: the rotation rows of X_d and X_d' are 0.
# - Contact: a point contact at the task frame's origin, so the contact wrench's torque about
#   the frame is zero and the rotation rows are pure motion (orientation) axes; the force
#   direction is -n on x, z (0 on y and on the rotation rows).
# - Contact model: the Duffing foam of ../base.yaml, 10 N at D = 27 mm.
# - Desired motion (minimum jerk, at rest at each waypoint): from 3 cm above the table
#   (y = -0.1) to 2 cm inside it in 0.8 s (the contact phase starts when X_d crosses the
#   surface, at t = 0.44 s), hold until 1.5 s while the force settles, slide 20 cm along +y
#   to 4.0 s, hold to 5.0 s. F_d = 10 N.
robot:
  task_axes: [x, y, z, rx, ry, rz]
environment:
  surface: {point: [0.5, 0.0, 0.3], normal: [-0.3420201433256687, 0.0, 0.9396926207859084]}
desired:
  orientation: {type: normal, approach_axis: z}
  motion:
    type: minimum_jerk
    #            3 cm out, y = -0.1     2 cm in, y = -0.1       2 cm in, y = +0.1
    waypoints: [[0.489739, -0.1, 0.328191], [0.50684, -0.1, 0.281206],
                [0.50684, -0.1, 0.281206], [0.50684, 0.1, 0.281206],
                [0.50684, 0.1, 0.281206]]
    times: [0.0, 0.8, 1.5, 4.0, 5.0]
