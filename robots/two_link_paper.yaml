# The paper's two-link arm as a reusable scenario fragment (include it with `extends:` or load it
# with vicontrol.robot.paper.paper_robot_spec()).
#
# True parameters (the plant): m1 = m2 = 1 kg, l1 = l2 = 1 m, g = 9.8 m/s^2 along -y.
# Nominal parameters (the controller's model), from Sec. 4.2: m1 = 0.8 kg, m2 = 0.9 kg,
# l1 = 1.1 m, l2 = 0.9 m. They are expressed as an inertial perturbation: the kinematics stay
# true (the controller knows where its end-effector is) and each point mass moves to 1.1 m and
# 0.9 m from its joint. See docs/paper-realisation.md for why.
robot:
  urdf: two_link_paper.urdf
  task_frame: ee
  task_axes: [x, y]
  gravity: [0.0, -9.8, 0.0]
nominal:
  links:
    link1: {mass: 0.8, com: [1.1, 0.0, 0.0]}
    link2: {mass: 0.9, com: [0.9, 0.0, 0.0]}
