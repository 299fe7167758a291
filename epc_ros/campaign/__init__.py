"""The fault campaign (``epc-faults``): a grid of faults x operating points x clutch profiles
in closed loop with the ECU, offline, on the sweep's Dask engine; scored, reported. No ROS."""

from .report import coverage, write_report
from .run import evaluate_group, run_campaign, score
from .spec import CampaignError, CampaignSpec, FaultCase, load_spec, parse_spec

__all__ = ["CampaignError", "CampaignSpec", "FaultCase", "coverage",
           "evaluate_group", "load_spec", "parse_spec", "run_campaign", "score", "write_report"]
