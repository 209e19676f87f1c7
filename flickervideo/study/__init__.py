"""The study stage: the seed paper's validation study and its report.

Contract: batched configurations of one pixel (no image), through the same timing, integral and
metric code as the renderer. Loaded lazily (its report draws with matplotlib).

- :func:`run_p2020_study` with :class:`P2020Config` (defaults: the paper's Table 2);
- :func:`write_p2020_report` writes ``results.csv``, the figures and ``summary.md``.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
