"""Deprecated: the old home of the stages and the output folder, kept for one release as thin
re-exports (`derive.pipeline.generate` and the rest). Use derive.app (the stages), derive.output
(the output folder's transaction) and derive.readers (`read`) instead."""
from derive.app import (
           CLOSED_FORM_JOINTS,
           EXPANDED_ARM_JOINTS,
           Stages,
           arm_matrix_pays,
           derive_all,
           derive_robot,
           generate,
           shipped_robots,
)
from derive.ir import Derivation
from derive.output import MANIFEST, OutputError, Plan, Run, diff_tree, plan_tree, read_manifest, write_atomically, write_tree
from derive.readers import read as read_description

__all__ = ["CLOSED_FORM_JOINTS", "EXPANDED_ARM_JOINTS", "MANIFEST", "Derivation", "OutputError", "Plan", "Run", "Stages",
           "arm_matrix_pays", "derive_all", "derive_robot", "diff_tree", "generate", "plan_tree", "read_description",
           "read_manifest", "shipped_robots", "write_atomically", "write_tree"]
