"""Benchmark tasks with exact expected returns (seed Chapter 5)."""

from __future__ import annotations

from mis_theory.tasks.cartpole import CartPoleSwingUp
from mis_theory.tasks.lqg import LQG, ArmMeans, BestArm
from mis_theory.tasks.mountain_car import MountainCarContinuous

__all__ = ["LQG", "ArmMeans", "BestArm", "MountainCarContinuous", "CartPoleSwingUp"]
