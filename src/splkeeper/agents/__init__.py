"""Agents: the SARSA(lambda) facade, its settings and files, and the native runs of learned and
hand-coded keepers."""

from splkeeper.agents.io import FORMAT_VERSION, read_agent_file, write_agent_file
from splkeeper.agents.native import BASELINES, LEARNED, run_native
from splkeeper.agents.sarsa import SarsaLambda
from splkeeper.agents.settings import TASK_DEFAULTS, SarsaSettings, task_settings

__all__ = [
    "BASELINES",
    "FORMAT_VERSION",
    "LEARNED",
    "SarsaLambda",
    "SarsaSettings",
    "TASK_DEFAULTS",
    "read_agent_file",
    "run_native",
    "task_settings",
    "write_agent_file",
]
