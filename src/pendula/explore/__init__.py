"""The browser explorer (``pendula explore``): live views of a chain in a local web page.

The layer after :mod:`pendula.paper`: :mod:`~pendula.explore.state` (the controls' values,
checked, as a chain and a damping) and :mod:`~pendula.explore.compute` (what the page
shows, through pendula's public API) need no browser and no Panel;
:mod:`~pendula.explore.figures` (Bokeh figures), :mod:`~pendula.explore.controls` (the
page's widgets and layout), :mod:`~pendula.explore.app` (its behaviour) and
:mod:`~pendula.explore.server` (serving it) import Panel and Bokeh (``pip install
"pendula[explore]"``).
"""

from __future__ import annotations

from .compute import LIMITS, Views, compute_views, gap_edges_text
from .state import Settings, parse_list

__all__ = ["Settings", "parse_list", "Views", "compute_views", "gap_edges_text", "LIMITS"]
