# Panda in free space reaching out to an almost stretched arm and back: the singularity check.
# (No wall: environment null; the base's nominal model, robot and gains otherwise.)
#
# The task point goes from (0.5, 0, 0.5) m to (0.93, 0, 0.5) m in 2 s (minimum jerk), holds
# 0.5 s and comes back by 4.5 s. At 0.93 m the arm is 5 mm short of its reach: the smallest
# singular value of J falls from 0.3 to 0.024 m/rad, the manipulability sqrt(det J J^T) from
# 0.16 to 0.027, and the smallest eigenvalue of J M^-1 J^T to 0.010 1/kg.
# controller.singularity damps the task-space inverse below 0.05 1/kg (max_damping 0.01 1/kg):
# at 0.93 m d would be 0.0064, a task inertia along the stretched direction of 61 kg instead of
# 98 kg. The price of damped least squares: the reference along that direction is followed
# less stiffly; the peak error is 11 mm (7 mm with the default, practically undamped, inverse)
# and the arm stops ~1 cm short (manipulability down to 0.07). Both the manipulability and the
# damping are recorded (signals ctrl_manipulability, ctrl_damping). Generator: constant (the
# free-space filter only).
name: "Panda, free-space stretch: FBAVIC"
extends: fbavic.yaml
environment: null
generator:
  type: constant
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
desired:
  force: 0.0
  motion:
    type: minimum_jerk
    waypoints: [[0.5, 0.0, 0.5], [0.93, 0.0, 0.5], [0.93, 0.0, 0.5], [0.5, 0.0, 0.5]]
    times: [0.0, 2.0, 2.5, 4.5]
controller:
  singularity: {threshold: 0.05, max_damping: 0.01}
simulation:
  duration: 4.5
