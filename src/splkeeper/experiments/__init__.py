"""Experiments: training runs into run folders, evaluation against baselines, plots, reports."""

from splkeeper.experiments.evaluate import evaluate_run
from splkeeper.experiments.plotting import plot_run
from splkeeper.experiments.train import TrainSpec, load_agents, train

__all__ = ["TrainSpec", "evaluate_run", "load_agents", "plot_run", "train"]
