"""The learner's flags of `splkeeper train` and the settings they give.

The flags are generated from the core's declaration of the learner settings
(:func:`splkeeper.agents.settings.add_cli_arguments`), one per setting, plus ``--agent-set`` for
any setting as TOML. Each value is checked on its own while parsing; the settings given are then
checked together by the core over the task's tuned ones, and a refusal names the flags and values
that cause it.
"""

from __future__ import annotations

import argparse
from typing import Any

from splkeeper.agents.settings import add_cli_arguments, flag_of, settings_from_cli
from splkeeper.cli.arguments import key_value

_AGENT_SET = "--agent-set"
_AGENT_SET_DEST = "learner_agent_sets"


def add_learner_arguments(group: argparse._ArgumentGroup) -> None:
    """Adds one flag per learner setting, and --agent-set for any setting, to `group`."""
    add_cli_arguments(group)
    group.add_argument(_AGENT_SET, dest=_AGENT_SET_DEST, metavar="KEY=VALUE", action="append", default=[],
                       help="any learner setting as TOML (repeatable), e.g. trace_threshold=1e-3")


def learner_settings(args: argparse.Namespace) -> dict[str, Any]:
    """The learner settings the user gave (args.task's and args.agent's learner), under the
    core's keys; a bad value raises ValueError naming its flag and value."""
    given: dict[str, tuple[str, Any]] = {}  # key -> (the flag as typed, value)
    for key, value in settings_from_cli(args).items():
        text = ",".join(map(str, value)) if isinstance(value, list) else value
        given[key] = (f"{flag_of(key)} {text}", value)
    for item in getattr(args, _AGENT_SET_DEST):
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
