# Panda, tilted wall, 6-D pose task (base.yaml): FBAVIC driven by PBAVITG.
#
# The generator and the controller of ../fbavic.yaml (read the reasons there), on six axes:
# k_s = 500 and the robust gain w0 = 2 act on every axis (N on x, y, z; N m on rx, ry, rz),
# Lambda = 10 1/s on the motion axes (the rotation axes included) and the FLS keeps one column
# of Theta per axis (6 columns).
name: "Panda, tilted wall, 6-D pose: FBAVIC + PBAVITG"
extends: [../fbavic.yaml, base.yaml]
controller:
  k_s: [500.0, 500.0, 500.0, 4.0, 4.0, 4.0]
  w0: [2.0, 2.0, 2.0, 0.2, 0.2, 0.2]
