# Kinova on the cylinder with the tool held normal (base.yaml): the paper's method, FBAVIC
# driven by PBAVITG.
#
# Generator: the paper's free-space impedance (1, 50, 500); contact impedance m_d = 1,
# b_d = 20, k_d = 25 with alpha = 0.001 (Routh bound 0.0196), slow on purpose as for the Panda
# (configs/arms/panda/fbavic.yaml). force_ramp = 0.4 s (both methods): with the step of F_d at
# contact entry the reference pushes the tool in at twice its approach speed and the elbow
# (joint 3) passes its 0.63 rad/s limit, with either method (measured on this version: 1.15 and
# 1.13 times the limit for FBAVIC and the impedance baseline).
# Controller, translational axes: k_s = 150 N s/m (chosen on the 3-axis task, whose smallest
# task inertia was 0.34 kg; the 6-D M_x's three large eigenvalues are 2.0 to 3.9 kg); Lambda = 10 1/s on the motion directions; lambda_contact =
# 0.02 m/(N s) along the local normal, a force loop gain of 3 N/N (0.05 drove joints 2 and 5
# past their velocity limits at contact entry in the 3-axis version). Robust term tanh,
# boundary layer 5 cm/s (rad/s on rx, ry, rz), w0 = 1 N. FLS: the paper's centres and width,
# one column of Theta per axis.
# Rotation axes: the gripper's roll about the approach axis has a task inertia of 7e-4 kg m^2
# (the smallest eigenvalue of the nominal 6-D M_x at the initial posture), so k_s =
# 0.45 N m s/rad and w0 = 0.02 N m there: the coupled damping check (vicontrol/checks.py) gives
# T max eig(M_x^-1 D) = 0.62 at T = 1 ms, the margin of the Panda's and the UR5's 6-D scenarios;
# the impedance baseline (impedance.yaml) is set to the same margin. Measured on this version:
# k_s = 1 still runs, 1.5 diverges (the last wrist joint saturates).
name: "Kinova, cylinder press-and-slide, 6-D pose: FBAVIC + PBAVITG"
extends: base.yaml
generator:
  type: pbavitg
  free: {m_d: 1.0, b_d: 50.0, k_d: 500.0}
  contact: {m_d: 1.0, b_d: 20.0, k_d: 25.0}
  alpha: 0.001
  force_ramp: 0.4
controller:
  type: fbavic
  k_s: [150.0, 150.0, 150.0, 0.45, 0.45, 0.45]
  lambda_free: 10.0
  lambda_contact: 0.02
  lambda_contact_motion: 10.0
  w0: [1.0, 1.0, 1.0, 0.02, 0.02, 0.02]
  robust: tanh
  robust_width: 0.05
  contact_error: force
  adaptive: {gamma: 100.0, eta: 0.01}
