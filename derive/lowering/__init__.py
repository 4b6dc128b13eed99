"""The lowering: the catalogue of generated functions (`catalogue`: spec -> the algorithm that builds
it) and each spec lowered to its cheapest straight-line `derive.ir.Program` (`lowering`: CSE, the
cheapest variant by operation count, the grouped-parameter split)."""
from derive.lowering import catalogue
from derive.lowering.catalogue import THOROUGH_JOINTS, arguments, expanded_pays, function_specs, wrists
from derive.lowering.lowering import cheapest_forward_dynamics, cholesky_counts, cse_program, grouped_inverse_dynamics

__all__ = ["THOROUGH_JOINTS", "arguments", "catalogue", "cheapest_forward_dynamics", "cholesky_counts",
           "cse_program", "expanded_pays", "function_specs",
           "grouped_inverse_dynamics", "wrists"]
