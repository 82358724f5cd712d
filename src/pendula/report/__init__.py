"""Reports: the Markdown/HTML writer and :func:`~pendula.analyze`, the report of a user's
own chain."""

__all__: list[str] = []
