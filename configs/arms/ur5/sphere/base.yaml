# Universal Robots UR5 (example-robot-data `ur5`) polishing a soft ball: the tool presses 20 N on
# the ball near its top and follows a small circle around the top. Shared base: each scenario
# file of this folder `extends:` it and sets the generator and the controller. It extends the
# table scenarios' base (../base.yaml: robot, nominal model, contact model, simulation settings,
# 5 s) and switches the surface to a sphere (the base plane's point and normal do not carry
# over: a surface without `type:` is a plane, and a new type keeps only its own keys).
#
# - Ball: radius 0.2 m, centred at (0.45, 0.10, -0.10) m, its top at (0.45, 0.10, 0.10) m (the
#   table's height in ../base.yaml). Contact model as on the table: Duffing a1 = 500 N/m,
#   a2 = 2e5 N/m^3, 20 N at a depth of 30 mm.
# - Force direction: fixed for the run, -n at the ball's point closest to reference_point, the
#   top of the ball: world -z; x and y are the motion axes. The plant's contact acts along the
#   local normal at every step. On the circle (radius 3 cm around the top, the tool 30 mm deep,
#   0.17 m from the centre) the local normal is tilted by asin(0.03 / 0.17) = 10 deg from +z
#   (10.6 deg measured with the tracking error): the normal force is regulated to F_d and
#   about 18 % of it (3.7 N at 20 N) pushes the tool outward in the x-y plane, which the motion
#   axes hold. That is why the circle is small and centred on the top; per-step normals (the
#   force direction following the local normal) come with the 6-D task.
# - Desired motion (type circle): radius 3 cm around the vertical through the top, 1.8 cm below
#   the ball's surface there (z = 0.08 m, the surface on the circle is at z = 0.0977 m), so the
#   generator's contact phase (d . X_d >= x_e) is on from t = 0. At rest at its start point
#   (phase 0: +x of the centre) until t = 0.8 s while the force builds up, the angular speed
#   then rising to 2 rad/s over 0.8 s (minimum jerk), 6 cm/s on the circle, 1.1 turns by 5 s.
#   F_d = 20 N.
# - Initial state: the tool 1 mm outside the ball (along its normal) at the circle's start point,
#   (0.48015, 0.10, 0.09874) m, q by inverse kinematics from the table scenarios' pose.
# - Null-space posture: the same arm pose with the tool at the top of the ball.
extends: ../base.yaml
environment:
  surface:
    type: sphere
    centre: [0.45, 0.10, -0.10]
    radius: 0.2
    reference_point: [0.45, 0.10, 0.10]
desired:
  force: 20.0
  motion:
    type: circle
    centre: [0.45, 0.10, 0.08]
    radius: 0.03
    normal: [0.0, 0.0, 1.0]
    omega: 2.0
    phase: 0.0
    start: 0.8
    ramp: 0.8
initial:
  q: [-0.0203, -1.1673, 1.8808, -1.5458, -1.564, 0.0]
controller:
  null_space: {stiffness: 10.0, damping: 2.0, posture: [-0.0208, -1.2154, 1.9484, -1.5158, -1.5686, 0.0]}
