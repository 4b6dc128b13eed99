"""Function specs and their lowering to code, in three stages:

- `types`: what a generated function takes and returns, and the Program it is lowered to;
- `catalogue`: the generated functions (the one place to add an algorithm);
- `lowering`: CSE and the choice of the cheapest variant, and the grouped-parameter split.
"""
from derive.specs.catalogue import THOROUGH_JOINTS, arguments, expanded_pays, function_specs, wrists
from derive.specs.lowering import cse_program, grouped_inverse_dynamics
from derive.specs.types import Argument, FunctionSpec, Output, Program, operation_count

__all__ = ["THOROUGH_JOINTS", "Argument", "FunctionSpec", "Output", "Program", "arguments", "cse_program",
           "expanded_pays", "function_specs", "grouped_inverse_dynamics", "operation_count", "wrists"]
