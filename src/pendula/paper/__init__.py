"""The paper's figures and table, regenerated from pendula's public API.

Al Ba'ba'a, Callanan & Nouh, "Emergence of Pseudo-Phononic Gaps in Periodically
Architected Pendulums", Frontiers in Materials 6:119 (2019). Each recipe here is what a
user's script would do; :func:`pendula.paper.reproduce.reproduce` runs them all.
"""

from __future__ import annotations

__all__ = ["cases", "experiment", "figures", "report", "reproduce"]
