"""Metrics and tables."""
from rehabgp.evaluation.metrics import (motion_spread, normalised_rmse, resample_to, rmse, sample_rmse_stats,
                                        time_normalised_mean)
from rehabgp.evaluation.tables import format_table

__all__ = ["rmse", "normalised_rmse", "motion_spread", "resample_to", "time_normalised_mean", "sample_rmse_stats",
           "format_table"]
