"""Carrying a learned keeper onto the robot: ``splkeeper export`` writes a run's agent as a policy
file (or a C++ header) that the header-only C++ runtime ``cpp/include/splkeeper/deploy/`` loads.

    from splkeeper.deploy import export_run, PolicyRuntime
    path = export_run("runs/catch-sarsa-...", seed=0, out="catch.splkpol")
    runtime = PolicyRuntime(path.read_bytes())    # the C++ runtime, for checks and timing
    actions = runtime.decide(observations)        # (n, action_width) int32

The file layout is documented in docs/policy_file.md.
"""

from splkeeper.deploy.export import FORMATS, export_agent, export_run, policy_status
from splkeeper._core import PolicyRuntime, POLICY_FORMAT_VERSION

__all__ = ["FORMATS", "POLICY_FORMAT_VERSION", "PolicyRuntime", "export_agent", "export_run", "policy_status"]
