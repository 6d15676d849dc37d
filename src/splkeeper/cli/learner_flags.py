"""The learner's flags of `splkeeper train` and the settings they give.

Each flag maps to one setting of the core (splkeeper.agents.settings). The settings given are
checked by the core over the task's tuned ones, and a refusal names the flags and values that
cause it.
"""

from __future__ import annotations

import argparse
from typing import Any

from splkeeper.agents.settings import EXPLORATIONS, FEATURES, TRACES
from splkeeper.cli.arguments import finite_float, int_or_list, key_value, nonnegative_int, positive_int

# flag -> (the core's setting key, argparse keywords)
_FLAGS: dict[str, tuple[str, dict[str, Any]]] = {
    "--features": ("features", {"choices": FEATURES, "help": "feature coder: tile coding or Gaussian RBFs"}),
    "--tilings": ("num_tilings", {"type": positive_int, "metavar": "N",
                                  "help": "tile coding: offset tilings (active features)"}),
    "--tiles-per-dim": ("tiles_per_dim", {"type": int_or_list, "metavar": "N[,N...]",
                                          "help": "tile coding: tiles across each dimension (one value, or one per dimension)"}),
    "--memory-size": ("memory_size", {"type": nonnegative_int, "metavar": "N",
                                      "help": "tile coding: hashed table entries (0: every tile exactly)"}),
    "--alpha": ("alpha", {"type": finite_float, "metavar": "X", "help": "step size per unit of active features"}),
    "--lambda": ("lambda", {"type": finite_float, "metavar": "X", "help": "eligibility trace decay"}),
    "--gamma": ("gamma", {"type": finite_float, "metavar": "X", "help": "discount factor per decision"}),
    "--trace": ("trace", {"choices": TRACES, "help": "eligibility traces"}),
    "--exploration": ("exploration", {"choices": EXPLORATIONS, "help": "exploration strategy"}),
    "--epsilon": ("epsilon_start", {"type": finite_float, "metavar": "X", "help": "epsilon of the first episode"}),
    "--epsilon-decay": ("epsilon_decay", {"type": finite_float, "metavar": "X",
                                          "help": "factor applied to epsilon after every episode"}),
    "--epsilon-min": ("epsilon_min", {"type": finite_float, "metavar": "X", "help": "floor of the decayed epsilon"}),
    "--temperature": ("temperature_start", {"type": finite_float, "metavar": "X",
                                            "help": "softmax temperature of the first episode"}),
    "--temperature-decay": ("temperature_decay", {"type": finite_float, "metavar": "X",
                                                  "help": "factor applied to the temperature every episode"}),
    "--initial-weight": ("initial_weight", {"type": finite_float, "metavar": "X",
                                            "help": "starting value of every weight (> 0: optimistic)"}),
}
_AGENT_SET = "--agent-set"


def _dest(key: str) -> str:
    # Apart from the other arguments of the namespace (and "lambda" is a Python keyword).
    return f"learner_{key}"


def add_learner_arguments(group: argparse._ArgumentGroup) -> None:
    """Adds one flag per learner setting, and --agent-set for any setting, to `group`."""
    for flag, (key, kwargs) in _FLAGS.items():
        group.add_argument(flag, dest=_dest(key), **kwargs)
    group.add_argument(_AGENT_SET, dest=_dest("sets"), metavar="KEY=VALUE", action="append", default=[],
                       help="any learner setting as TOML (repeatable), e.g. trace_threshold=1e-3")


def learner_settings(args: argparse.Namespace) -> dict[str, Any]:
    """The learner settings the user gave (args.task's and args.agent's learner), under the
    core's keys; a bad value raises ValueError naming its flag and value."""
    given: dict[str, tuple[str, Any]] = {}  # key -> (the flag as typed, value)
    for flag, (key, _) in _FLAGS.items():
        value = getattr(args, _dest(key))
        if value is not None:
            text = ",".join(map(str, value)) if isinstance(value, list) else value
            given[key] = (f"{flag} {text}", value)
    for item in getattr(args, _dest("sets")):
        key, value = key_value(_AGENT_SET, item)
        given[key] = (f"{_AGENT_SET} {item}", value)
    settings = {key: value for key, (_, value) in given.items()}
    error = _refusal(args, settings)
    if error is None:
        return settings
    # The flags without which the rest is accepted (e.g. --epsilon below --epsilon-min: both).
    culprits = [typed for key, (typed, _) in given.items()
                if _refusal(args, {k: v for k, v in settings.items() if k != key}) is None]
    if culprits:
        raise ValueError(f"{' '.join(culprits)}: {error}")
    for key, (typed, value) in given.items():  # more than one value is wrong: the first refused alone
        alone = _refusal(args, {key: value})
        if alone is not None:
            raise ValueError(f"{typed}: {alone}")
    raise ValueError(f"{' '.join(typed for typed, _ in given.values())}: {error}")


def _refusal(args: argparse.Namespace, settings: dict[str, Any]) -> str | None:
    """Why the learner refuses `settings` over the task's tuned ones, or None."""
    from splkeeper.agents import task_settings
    from splkeeper.experiments.train import check_learner_settings

    try:
        check_learner_settings(args.task, args.agent, task_settings(args.task, settings).to_dict(), {})
    except (ValueError, TypeError) as error:
        return str(error)
    return None
