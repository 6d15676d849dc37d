"""Carrying a learned keeper onto the robot: ``splkeeper export`` writes a run's agent as a policy
file (or a C++ header) that the header-only C++ runtime ``cpp/include/splkeeper/deploy/`` loads.

    from splkeeper.deploy import export_run, PolicyRuntime
    [path] = export_run("runs/catch-sarsa-...", seed=0, out="catch.splkpol")
    runtime = PolicyRuntime(path.read_bytes())    # the C++ runtime, for checks and timing
    actions = runtime.decide(observations)        # (n, action_width) int32

    # The joined keeper: two policies (positioning, catching), one runtime over both.
    positioning, catching = export_run("runs/keeper-...", out="keeper.splkpol")
    keeper = KeeperRuntime(positioning.read_bytes(), catching.read_bytes())
    levels_and_motion = keeper.decide(obs)           # a Keeper observation

The file layout is documented in docs/policy_file.md.
"""

from splkeeper.deploy.export import FORMATS, export_agent, export_keeper, export_run, keeper_paths, policy_status
from splkeeper._core import KeeperRuntime, PolicyRuntime, POLICY_FORMAT_VERSION

__all__ = ["FORMATS", "POLICY_FORMAT_VERSION", "KeeperRuntime", "PolicyRuntime", "export_agent", "export_keeper",
           "export_run", "keeper_paths", "policy_status"]
