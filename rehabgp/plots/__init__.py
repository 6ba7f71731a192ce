"""Figures: latent spaces, skeletons and robot poses (matplotlib, Agg backend)."""
from rehabgp.plots.latent import plot_latent_space
from rehabgp.plots.poses import plot_poses, draw_skeleton

__all__ = ["plot_latent_space", "plot_poses", "draw_skeleton"]
