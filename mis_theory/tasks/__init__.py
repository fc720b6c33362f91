"""Benchmark tasks with exact expected returns (seed Chapter 5)."""

from __future__ import annotations

from mis_theory.tasks.lqg import LQG, ArmMeans, BestArm

__all__ = ["LQG", "ArmMeans", "BestArm"]
