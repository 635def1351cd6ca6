# Panda, tilted wall, 6-D pose task (base.yaml): the Cartesian impedance baseline tracking the
# PBAVITG reference, with the generator and gains of ../impedance.yaml (read the reasons there):
# K = 3000 per axis (N/m on x, y, z; N m/rad on rx, ry, rz), critically damped on the nominal
# 6-D task inertia.
name: "Panda, tilted wall, 6-D pose: impedance + PBAVITG"
extends: [../impedance.yaml, base.yaml]
controller:
  stiffness: [3000.0, 3000.0, 3000.0, 100.0, 100.0, 100.0]
