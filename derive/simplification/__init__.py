"""The simplification policy: the one place that decides how expressions are kept small and how
two expressions are proved equal.

- `normal_form`: C_i/S_i symbols for the joint angles and the unique expanded normal form (proofs,
  closed forms, small robots);
- `rewrites`: cheaper straight-line code (common factors, hoisted constants, Gauss's complex
  product, scale factors folded into C_i/S_i);
- `cost`: the operation counts that judge every rewrite and every choice between programs.
"""
from derive.simplification.cost import leading_term, minus_sign, operation_counts
from derive.simplification.normal_form import (
                                                diff_joint,
                                                equal,
                                                from_trig_symbols,
                                                normal_form,
                                                normal_matrix,
                                                time_derivative,
                                                to_trig_symbols,
                                                trig_pairs,
                                                trig_symbols,
)
from derive.simplification.rewrites import (
                                                distribute_constants,
                                                drop_dead,
                                                factor_common,
                                                gauss_products,
                                                hoist_constants,
                                                scaled_trig,
)

__all__ = ["diff_joint", "distribute_constants", "drop_dead", "equal", "factor_common", "from_trig_symbols", "gauss_products",
           "hoist_constants", "leading_term", "minus_sign", "normal_form", "normal_matrix", "operation_counts", "scaled_trig",
           "time_derivative", "to_trig_symbols", "trig_pairs", "trig_symbols"]
