"""The algorithms, one module per family: kinematics (`kinematics`, on DH rows; `placement`, the
engine's joint placements), the customized Newton-Euler recursion (`customized`: inverse dynamics,
mass matrix, forward kinematics and Jacobian for code), its derivatives and energies
(`derivatives`, by forward-mode `differentiation` of the recorded program), the regressor and base
parameters (`regressor`, `base_parameters`), the expanded textbook forms (`dynamics`) and the
inverse kinematics (`inverse_kinematics`). Each returns sympy objects; none prints."""
