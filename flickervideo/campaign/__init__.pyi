from .checks import CHECK_ALL, check_configurations, configuration_error
from .keys import find_scene_key
from .load import (
    SHIPPED,
    absolute_metric,
    campaign_from_dict,
    campaign_schema,
    is_campaign_file,
    load_campaign,
    shipped_campaign,
)
from .plan import CampaignPlan, config_seed
from .space import AxisError, Space, build_space, probe_values
from .spec import AxisSpec, CampaignFile, MetricEntry, SampleSpec, SpaceFile, metric_spec

__all__ = [
    "CHECK_ALL",
    "SHIPPED",
    "AxisError",
    "AxisSpec",
    "CampaignFile",
    "CampaignPlan",
    "MetricEntry",
    "SampleSpec",
    "Space",
    "SpaceFile",
    "absolute_metric",
    "build_space",
    "campaign_from_dict",
    "campaign_schema",
    "check_configurations",
    "config_seed",
    "configuration_error",
    "find_scene_key",
    "is_campaign_file",
    "load_campaign",
    "metric_spec",
    "probe_values",
    "shipped_campaign",
]
