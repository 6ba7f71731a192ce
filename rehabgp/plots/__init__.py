"""Figures: latent spaces, skeletons, robot poses and robot trajectories (matplotlib, Agg backend)."""
from rehabgp.plots.imitation import imitation_figures
from rehabgp.plots.latent import plot_latent_space
from rehabgp.plots.poses import plot_poses, draw_skeleton
from rehabgp.plots.trajectories import plot_robot_motion

__all__ = ["plot_latent_space", "plot_poses", "draw_skeleton", "plot_robot_motion", "imitation_figures"]
