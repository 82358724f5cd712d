"""Periodic steady states of the full nonlinear chain by harmonic balance.

Placeholder docstring; completed below.
"""
