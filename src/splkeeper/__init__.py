"""splkeeper: learned RoboCup SPL goalkeepers.

A fast simulator of the SPL goal scene with the paper's catching and positioning tasks as
Gymnasium environments (``splkeeper/Catch-v0``, ``splkeeper/Position-v0``), registered when this
package is imported.
"""

from splkeeper import _core
from splkeeper.envs import ENV_IDS, CatchEnv, CatchVectorEnv, PositionEnv, PositionVectorEnv

__version__ = "0.1.0"

__all__ = ["ENV_IDS", "CatchEnv", "CatchVectorEnv", "PositionEnv", "PositionVectorEnv", "__version__", "_core"]
