"""Inverse-kinematics families, one module each, found by name (derive.plugins): a description's
`inverse_kinematics = "NAME"` is the module derive.algorithms.ik.NAME, which gives `derive(robot)`
(the closed form; ModelError when the robot is not of the family) and `program(robot, ik)` (its
steps, ready to print, naming the family's templates templates/c/ik/NAME.j2 and
templates/python/ik/NAME.py.j2)."""
