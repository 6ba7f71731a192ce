"""Mapping held-out human sequences to robot angles (the core demo's table).

For every exercise, held-out therapist sequences and the patient's correct sequences go
through the back constraint to the latent space and on to the robot; the table gives
the RMSE in degrees against their robot ground truth and the RMSE normalised by the
ground truth's spread (mean over motors of each motor's standard deviation), beside
the baseline of predicting the mean training pose.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from omegaconf import DictConfig

from rehabgp.data.datasets import select, training_arrays
from rehabgp.evaluation import format_table, normalised_rmse, rmse
from rehabgp.workflow import TrainedModel

__all__ = ["evaluate"]


def evaluate(cfg: DictConfig, trained: TrainedModel, source: Any, logger: Any = None, out_dir: Any = None
             ) -> tuple[dict[str, Any], str]:
    """``({"mapping": {...}}, table text)`` for held-out therapist and patient correct sequences."""
    role = trained.model.human_view
    train_seqs = select(source.sequences(), role=role, split="train")
    _, R_train = training_arrays(train_seqs, trained.human_space, trained.robot_space)
    mean_pose = R_train.mean(0)
    results: dict[str, Any] = {}
    rows = []
    groups = [("therapist", "therapist (held out)"), ("patient", "patient")]
    for ex in source.exercises:
        results[ex] = {}
        for subject_role, label in groups:
            seqs = [s for s in select(source.sequences(), role=subject_role, exercise=ex, label="correct")
                    if s.split == "test" and s.robot is not None]
            if not seqs:
                continue
            errs, nerrs, base = [], [], []
            for s in seqs:
                mean, _ = trained.map_recording(s.human)
                truth = trained.robot_space.encode(s.robot)
                errs.append(rmse(mean, truth))
                nerrs.append(normalised_rmse(mean, truth))
                base.append(rmse(np.broadcast_to(mean_pose, truth.shape), truth))
            entry = {"rmse_deg": float(np.mean(errs)), "nrmse": float(np.mean(nerrs)),
                     "mean_pose_rmse_deg": float(np.mean(base))}
            results[ex][subject_role] = entry
            rows.append([ex, label, entry["rmse_deg"], entry["nrmse"], entry["mean_pose_rmse_deg"]])
    table = format_table(["exercise", "subject", "RMSE (deg)", "nRMSE", "mean-pose RMSE (deg)"], rows,
                         title="Human -> robot mapping of held-out sequences")
    return {"mapping": results}, table
