"""Behavioural cloning of the instructor: its paths replayed into examples (``instruct``, through the resumable
writer of ``collect``), DAgger rounds (``dagger``) and the whole experiment in one resumable run (``experiment``)."""

from planlearn.terrain.cloning.dagger import DaggerConfig, dagger
from planlearn.terrain.cloning.experiment import QUICK, Recipe, run_recipe
from planlearn.terrain.cloning.instruct import instruct, rerecord

__all__ = ["QUICK", "DaggerConfig", "Recipe", "dagger", "instruct", "rerecord", "run_recipe"]
