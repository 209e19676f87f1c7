from .keys import find_scene_key
from .load import SHIPPED, dataset_from_dict, dataset_schema, load_dataset, shipped_dataset
from .plan import DatasetPlan, config_seed
from .run import MARKER, OUTPUT, DatasetResult, run_dataset
from .spec import DatasetFile
from .task import render_chunk

__all__ = [
    "MARKER",
    "OUTPUT",
    "SHIPPED",
    "DatasetFile",
    "DatasetPlan",
    "DatasetResult",
    "config_seed",
    "dataset_from_dict",
    "dataset_schema",
    "find_scene_key",
    "load_dataset",
    "render_chunk",
    "run_dataset",
    "shipped_dataset",
]
