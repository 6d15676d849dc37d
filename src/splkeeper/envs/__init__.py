"""Gymnasium environments of the paper's two tasks and the joined keeper, registered on import of splkeeper."""

from gymnasium.envs.registration import register, registry

from splkeeper.envs import catch, keeper, position
from splkeeper.envs.catch import CatchEnv, CatchVectorEnv
from splkeeper.envs.keeper import KeeperEnv, KeeperVectorEnv
from splkeeper.envs.position import PositionEnv, PositionVectorEnv

ENV_IDS = ("splkeeper/Catch-v0", "splkeeper/Position-v0", "splkeeper/Keeper-v0")


def _register() -> None:
    if "splkeeper/Catch-v0" not in registry:
        register(
            id="splkeeper/Catch-v0",
            entry_point="splkeeper.envs.catch:CatchEnv",
            vector_entry_point="splkeeper.envs.catch:CatchVectorEnv",
            max_episode_steps=catch.SPEC["max_episode_steps"],
        )
    if "splkeeper/Position-v0" not in registry:
        register(
            id="splkeeper/Position-v0",
            entry_point="splkeeper.envs.position:PositionEnv",
            vector_entry_point="splkeeper.envs.position:PositionVectorEnv",
            max_episode_steps=position.SPEC["max_episode_steps"],
        )
    if "splkeeper/Keeper-v0" not in registry:
        register(
            id="splkeeper/Keeper-v0",
            entry_point="splkeeper.envs.keeper:KeeperEnv",
            vector_entry_point="splkeeper.envs.keeper:KeeperVectorEnv",
            max_episode_steps=keeper.SPEC["max_episode_steps"],
        )


_register()

__all__ = ["CatchEnv", "CatchVectorEnv", "KeeperEnv", "KeeperVectorEnv", "PositionEnv", "PositionVectorEnv", "ENV_IDS"]
