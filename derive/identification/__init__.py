"""Identification of the base parameters from measured torques: the models the estimators consume
and the measurements they fit (`models`), the estimators (`estimation`), and exciting trajectories,
filtering and simulated measurements (`excitation`). Everything is numpy (cvxpy for the physically
consistent estimate, pinocchio for the numeric reference model).

`derive.identification` keeps every name it had before it was split into this package (and
`derive.excitation` is a thin re-export), so notebooks and scripts keep working.
"""
from derive.identification.estimation import (
    PIN_ORDER,
    RANK_TOLERANCE,
    Estimate,
    StandardRegressor,
    base_reduction,
    consistent,
    joint_noise,
    link_parameters,
    model_from_generated,
    move_inertia,
    numeric_model,
    ols,
    physical_margin,
    pinocchio_standard_regressor,
    pivoted_qr,
    prediction_error,
    pseudo_inertia,
    random_states,
    standard_parameters,
    violations,
    wls,
)
from derive.identification.excitation import (
    FourierTrajectory,
    Limits,
    butterworth,
    condition_number,
    filtfilt,
    fit_to_limits,
    lfilter,
    measure,
    optimize_excitation,
    reversal_mask,
)
from derive.identification.models import (
    IdentificationModel,
    Measurements,
)
from derive.model.inertia import NSL, STANDARD_FIELDS, standard_names

__all__ = ["Estimate", "FourierTrajectory", "IdentificationModel", "Limits", "Measurements", "NSL", "PIN_ORDER",
           "RANK_TOLERANCE", "STANDARD_FIELDS", "StandardRegressor", "base_reduction", "butterworth",
           "condition_number", "consistent", "filtfilt", "fit_to_limits", "joint_noise", "lfilter",
           "link_parameters", "measure", "model_from_generated", "move_inertia", "numeric_model", "ols",
           "optimize_excitation", "physical_margin", "pinocchio_standard_regressor", "pivoted_qr",
           "prediction_error", "pseudo_inertia", "random_states", "reversal_mask", "standard_names",
           "standard_parameters", "violations", "wls"]
