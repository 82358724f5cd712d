"""The frequency domain: frequency responses in O(n) per frequency, poles and zeros,
steady-state fields, the paper's closed forms, export to scipy and python-control."""

__all__: list[str] = []
