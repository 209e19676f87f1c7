"""The report stage: figures and pages a person looks at.

Contract: reads a scene or the outputs of a run, never how results were computed.

- :func:`timing_diagram` (:mod:`~flickervideo.report.diagram`): a scene's exposure windows
  against its lights' waveforms.
"""

from .diagram import timing_diagram

__all__ = ["timing_diagram"]
