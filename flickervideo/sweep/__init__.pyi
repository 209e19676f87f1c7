from .campaign import CampaignSweep, load_campaign_sweep
from .engine import BATCH, ChunkResult, SweepPlan, evaluate_chunk, plan_sweep
from .load import SHIPPED, load_sweep, shipped_sweep, sweep_from_dict, sweep_schema
from .run import MARKER, SweepResult, run_sweep
from .scene_series import SceneFrames, SceneSeries, measure_scene
from .space import AxisError, Space, build_space, space_of
from .spec import SweepFile

__all__ = [
    "BATCH",
    "MARKER",
    "SHIPPED",
    "AxisError",
    "CampaignSweep",
    "ChunkResult",
    "SceneFrames",
    "SceneSeries",
    "Space",
    "SweepFile",
    "SweepPlan",
    "SweepResult",
    "build_space",
    "evaluate_chunk",
    "load_campaign_sweep",
    "load_sweep",
    "measure_scene",
    "plan_sweep",
    "run_sweep",
    "shipped_sweep",
    "space_of",
    "sweep_from_dict",
    "sweep_schema",
]
