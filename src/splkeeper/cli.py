"""The `splkeeper` command: train, evaluate, compare, plot and render runs; reproduce the paper.

    splkeeper train catch                      # 10 seeds x 1000 episodes into runs/<name>/
    splkeeper evaluate runs/<name>             # learned keeper vs the hand-coded ones
    splkeeper compare runs/a runs/b            # several runs, same scenarios, one table
    splkeeper plot runs/<name>                 # learning curve (the paper's Fig. 5 / Fig. 6)
    splkeeper render runs/<name>               # GIF of greedy episodes
    splkeeper reproduce                        # both experiments of the paper, with a report
    splkeeper presets --show paper             # the shipped presets, as TOML

Every command has --help. Exit codes: 0 success; 1 a file could not be read or written; 2 bad
usage or input ("error: ..." on stderr, naming the argument or value); 130 interrupted by
Ctrl+C (SIGINT); 143 stopped by SIGTERM. A stopped training run keeps what it finished: its
run.json says status "interrupted", episodes.csv holds the finished episodes and agents/ the
agents learned so far.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
from pathlib import Path
from typing import Any, Sequence

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

TASKS = ("catch", "position")
AGENTS = ("sarsa", "sarsa_decentralized")
# Words of the learner settings (splkeeper.agents.settings), spelled here so --help needs no core.
FEATURES = ("tile", "rbf")
TRACES = ("replacing", "accumulating")
EXPLORATIONS = ("epsilon_greedy", "softmax")
EXIT_OK, EXIT_FAILURE, EXIT_USAGE, EXIT_SIGINT, EXIT_SIGTERM = 0, 1, 2, 130, 143

EXIT_CODES = """exit codes: 0 success, 1 a file could not be read or written, 2 bad usage or input,
130 interrupted (Ctrl+C), 143 stopped by SIGTERM"""


# ---------------------------------------------------------------------------------------------
# Argument types and parsing
# ---------------------------------------------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    """argparse with the project's error line: usage, then "error: <message>", exit 2."""

    def error(self, message: str):  # noqa: D401 - argparse's hook
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"error: {message} (see '{self.prog} --help')\n")


class _Formatter(argparse.HelpFormatter):
    """Wraps prose paragraphs, keeps indented lines (examples) as they are, and appends the
    default where there is a meaningful one."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        import textwrap

        paragraphs = []
        for paragraph in text.split("\n\n"):
            lines = paragraph.splitlines()
            if any(line.startswith(" ") for line in lines) or paragraph.rstrip().endswith(":"):
                paragraphs.append("\n".join(indent + line for line in lines))
            else:
                paragraphs.append(textwrap.fill(" ".join(lines), width, initial_indent=indent, subsequent_indent=indent))
        return "\n\n".join(paragraphs)

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if (
            "%(default)" not in text
            and default is not None and default is not False and default != [] and default is not argparse.SUPPRESS
            and action.option_strings
            and not isinstance(action, (argparse._StoreTrueAction, argparse._HelpAction, argparse._VersionAction))
        ):
            text += " (default: %(default)s)"
        return text


def _int_at_least(least: int, kind: str):
    """An argparse type: an integer >= least, refused with a message naming the value."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < least:
            raise argparse.ArgumentTypeError(f"must be a {kind} integer, got {text!r}")
        return value

    return parse


_positive_int = _int_at_least(1, "positive")
_nonnegative_int = _int_at_least(0, "non-negative")


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def _positive_float(text: str) -> float:
    value = _finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


def _int_or_list(text: str) -> int | list[int]:
    """`8` or `4,6,4,6` (one value per observation dimension)."""
    try:
        values = [int(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} must be an integer or a comma-separated list of integers") from None
    if any(v < 1 for v in values):
        raise argparse.ArgumentTypeError(f"must be positive, got {text!r}")
    return values[0] if len(values) == 1 else values


def parse_value(text: str) -> Any:
    """A command-line value as a TOML value (`1`, `0.5`, `true`, `"paper"`, `[4, 6]`); a bare
    word that is not TOML (`outcome`) is taken as a string."""
    try:
        return tomllib.loads(f"value = {text}")["value"]
    except tomllib.TOMLDecodeError:
        return text


def _key_value(flag: str, item: str) -> tuple[str, Any]:
    key, sep, text = item.partition("=")
    key = key.strip()
    if not sep or not key or not text.strip():
        raise ValueError(f"{flag} {item!r} must look like key=value")
    return key, parse_value(text.strip())


# ---------------------------------------------------------------------------------------------
# The parser
# ---------------------------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    from splkeeper import __version__

    parser = _Parser(
        prog="splkeeper",
        description=__doc__.split("\n\n")[0] + "\n\n" + __doc__.split("\n\n")[1],
        epilog=EXIT_CODES,
        formatter_class=_Formatter,
    )
    parser.add_argument("--version", action="version", version=f"splkeeper {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    # train ------------------------------------------------------------------------------------
    p = sub.add_parser(
        "train", help="train a learned keeper into a run folder", formatter_class=_Formatter,
        description="Trains SARSA(lambda) keepers natively (seeds in threads), writes runs/<name>/, then "
        "evaluates them against the hand-coded keepers and plots the learning curve.",
        epilog="examples:\n  splkeeper train catch\n  splkeeper train position --agent sarsa_decentralized --seeds 5\n"
        "  splkeeper train catch --set catch.catching_threshold_mm=800 --alpha 0.1 --name thr800\n\n"
        "Ctrl+C stops the run; the folder keeps the finished episodes and agents (status \"interrupted\").\n\n"
        + EXIT_CODES,
    )
    p.add_argument("task", choices=TASKS, help="the paper's task: catch (stand or block) or position (walk commands)")
    g = p.add_argument_group("config and budget")
    g.add_argument("--preset", metavar="NAME", default="paper", help="shipped preset the config starts from (see `splkeeper presets`)")
    g.add_argument("--config", metavar="FILE.toml", help="TOML config file applied over the preset")
    g.add_argument("--set", dest="sets", metavar="SECTION.KEY=VALUE", action="append", default=[],
                   help="config value applied last, as TOML (repeatable), e.g. ball.rolling_deceleration_mm_s2=350")
    g.add_argument("--episodes", type=_positive_int, metavar="N", default=1000, help="training episodes per seed (the paper: 1000)")
    g.add_argument("--seeds", type=_positive_int, metavar="N", default=10, help="independent runs")
    g.add_argument("--seed", type=_nonnegative_int, metavar="S", default=0, help="base seed of scenarios and exploration")
    g.add_argument("--max-episode-steps", type=_positive_int, metavar="N",
                   help="time limit per episode in decisions (default: 300 catch, 200 position)")
    g.add_argument("--threads", type=_nonnegative_int, metavar="N", default=0, help="worker threads (0: one per core)")
    a = p.add_argument_group("agent (defaults: the task's tuned settings, splkeeper.agents.TASK_DEFAULTS)")
    a.add_argument("--agent", choices=AGENTS, default="sarsa",
                   help="one joint learner, or (position) one learner per velocity axis")
    a.add_argument("--features", choices=FEATURES, help="feature coder: tile coding or Gaussian RBFs")
    a.add_argument("--tilings", type=_positive_int, metavar="N", help="tile coding: offset tilings (active features)")
    a.add_argument("--tiles-per-dim", type=_int_or_list, metavar="N[,N...]",
                   help="tile coding: tiles across each dimension (one value, or one per dimension)")
    a.add_argument("--memory-size", type=_nonnegative_int, metavar="N",
                   help="tile coding: hashed table entries (0: every tile exactly)")
    a.add_argument("--alpha", type=_finite_float, metavar="X", help="step size per unit of active features")
    a.add_argument("--lambda", dest="lambda_", type=_finite_float, metavar="X", help="eligibility trace decay")
    a.add_argument("--gamma", type=_finite_float, metavar="X", help="discount factor per decision")
    a.add_argument("--trace", choices=TRACES, help="eligibility traces")
    a.add_argument("--exploration", choices=EXPLORATIONS, help="exploration strategy")
    a.add_argument("--epsilon", type=_finite_float, metavar="X", help="epsilon of the first episode")
    a.add_argument("--epsilon-decay", type=_finite_float, metavar="X", help="factor applied to epsilon after every episode")
    a.add_argument("--epsilon-min", type=_finite_float, metavar="X", help="floor of the decayed epsilon")
    a.add_argument("--temperature", type=_finite_float, metavar="X", help="softmax temperature of the first episode")
    a.add_argument("--temperature-decay", type=_finite_float, metavar="X", help="factor applied to the temperature every episode")
    a.add_argument("--initial-weight", type=_finite_float, metavar="X", help="starting value of every weight (> 0: optimistic)")
    a.add_argument("--agent-set", dest="agent_sets", metavar="KEY=VALUE", action="append", default=[],
                   help="any learner setting as TOML (repeatable), e.g. trace_threshold=1e-3")
    o = p.add_argument_group("output")
    o.add_argument("--runs-dir", metavar="DIR", default="runs", help="folder the run folder is created in")
    o.add_argument("--name", help="run folder name (default: <task>-<agent>-s<seed>-<UTC time>)")
    o.add_argument("--eval-episodes", type=_positive_int, metavar="N", default=200, help="evaluation episodes per seed")
    o.add_argument("--no-eval", action="store_true", help="skip the evaluation (no summary.json)")
    o.add_argument("--no-plot", action="store_true", help="skip the learning-curve plot")
    o.add_argument("--quiet", action="store_true", help="no progress bar and no table: print only the run folder")
    p.set_defaults(handler=cmd_train)

    # evaluate ---------------------------------------------------------------------------------
    p = sub.add_parser(
        "evaluate", help="evaluate a run's learned keeper and the hand-coded ones", formatter_class=_Formatter,
        description="Plays the run's learned policies greedily and every hand-coded keeper of the task on "
        "the same fresh scenarios; writes RUN/summary.json and prints a table. Needs only the run folder.",
        epilog=EXIT_CODES,
    )
    p.add_argument("run", metavar="RUN", help="run folder")
    p.add_argument("--episodes", type=_positive_int, default=200, metavar="N", help="evaluation episodes per seed")
    p.add_argument("--seed", type=_nonnegative_int, metavar="S", help="evaluation seed (default: the run's seed + 1000003)")
    p.add_argument("--json", action="store_true", help="print summary.json instead of the table")
    p.set_defaults(handler=cmd_evaluate)

    # compare ----------------------------------------------------------------------------------
    p = sub.add_parser(
        "compare", help="compare runs of one task on the same scenarios", formatter_class=_Formatter,
        description="Evaluates every run's learned policy and the task's hand-coded keepers on the SAME "
        "scenarios (one seed, one episode budget, the smallest seeds count of the runs, the first run's "
        "config) and prints one table. Runs of different tasks are refused.",
        epilog=EXIT_CODES,
    )
    p.add_argument("runs", metavar="RUN", nargs="+", help="run folders")
    p.add_argument("--episodes", type=_positive_int, default=200, metavar="N", help="evaluation episodes per seed")
    p.add_argument("--seed", type=_nonnegative_int, metavar="S", help="evaluation seed (default: the first run's seed + 1000003)")
    p.add_argument("--markdown", action="store_true", help="print a Markdown table")
    p.add_argument("--json", action="store_true", help="print the comparison as JSON")
    p.set_defaults(handler=cmd_compare)

    # plot -------------------------------------------------------------------------------------
    p = sub.add_parser(
        "plot", help="draw a run's learning curve", formatter_class=_Formatter,
        description="Draws RUN/learning_curve.png: mean reward per episode, mean over seeds with a 95 %% "
        "band, the hand-coded keepers (from summary.json) as dashed lines. Prints the PNG's path.",
        epilog=EXIT_CODES,
    )
    p.add_argument("run", metavar="RUN", help="run folder")
    p.add_argument("--smooth", type=_positive_int, default=10, metavar="K", help="moving average over K episodes")
    p.set_defaults(handler=cmd_plot)

    # render -----------------------------------------------------------------------------------
    p = sub.add_parser(
        "render", help="animate a run's learned keeper (GIF or MP4)", formatter_class=_Formatter,
        description="Plays greedy episodes of one seed's learned agent in the run's config and writes an "
        "animation (.gif with Pillow; .mp4 needs imageio and imageio-ffmpeg).",
        epilog=EXIT_CODES,
    )
    p.add_argument("run", metavar="RUN", help="run folder")
    p.add_argument("--episodes", type=_positive_int, default=3, metavar="N", help="episodes to play")
    p.add_argument("--seed", type=_nonnegative_int, metavar="S", help="seed of the first episode (default: the run's evaluation seed)")
    p.add_argument("--out", metavar="FILE.gif|FILE.mp4", help="animation to write (default: RUN/render.gif)")
    p.add_argument("--seed-index", type=_nonnegative_int, default=0, metavar="I", help="which seed's agent")
    p.add_argument("--fps", type=_positive_float, metavar="F", help="frames per second (default: real time)")
    p.add_argument("--max-steps", type=_positive_int, metavar="N", help="cut episodes after N decisions (default: the run's time limit)")
    p.add_argument("--every", type=_positive_int, default=1, metavar="N", help="keep every N-th decision's frame")
    p.set_defaults(handler=cmd_render)

    # reproduce --------------------------------------------------------------------------------
    p = sub.add_parser(
        "reproduce", help="run both experiments of the paper and write a report", formatter_class=_Formatter,
        description="Trains the catching keeper (sarsa) and the positioning keeper (sarsa, and "
        "sarsa_decentralized when the time budget allows) for the paper's 1000 episodes x 10 seeds, "
        "evaluates them against the hand-coded keepers, draws the learning curves, renders a short GIF "
        "per task and writes DIR/report.md beside what the paper reports. Under a minute on 2 cores.",
        epilog=EXIT_CODES,
    )
    p.add_argument("--out", metavar="DIR", help="report folder (default: reports/reproduce-<UTC time>)")
    p.add_argument("--seeds", type=_positive_int, default=10, metavar="N", help="seeds per experiment (the paper's figures: 10)")
    p.add_argument("--episodes", type=_positive_int, default=1000, metavar="N", help="training episodes per seed (the paper: 1000)")
    p.add_argument("--threads", type=_nonnegative_int, default=0, metavar="N", help="worker threads (0: one per core)")
    p.add_argument("--eval-episodes", type=_positive_int, default=200, metavar="N", help="evaluation episodes per seed")
    p.add_argument("--decentralized", choices=("auto", "yes", "no"), default="auto",
                   help="also train position/sarsa_decentralized: auto = if the time budget allows")
    p.add_argument("--render-episodes", type=_nonnegative_int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--budget-s", type=_positive_float, default=None, help=argparse.SUPPRESS)
    p.set_defaults(handler=cmd_reproduce)

    # presets ----------------------------------------------------------------------------------
    p = sub.add_parser(
        "presets", help="list the shipped presets, or show one as TOML", formatter_class=_Formatter,
        description="Lists the presets shipped in splkeeper/scenarios; --show prints one resolved over "
        "the paper preset, as a --config file would hold it.",
        epilog=EXIT_CODES,
    )
    p.add_argument("--show", metavar="NAME", help="print the preset NAME as TOML")
    p.set_defaults(handler=cmd_presets)
    return parser


# ---------------------------------------------------------------------------------------------
# Commands
# ---------------------------------------------------------------------------------------------


def _check_preset(name: str) -> None:
    from splkeeper import config as config_lib

    known = config_lib.presets()
    if name not in known:
        raise ValueError(f"--preset {name!r} is unknown (known presets: {', '.join(known)})")


def _config_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The --set values, each checked alone so an error names the one that is wrong."""
    from splkeeper import config as config_lib

    base = config_lib.load_preset(args.preset)
    if args.config:
        try:
            base = config_lib.merge(base, config_lib.load_toml(args.config))
            config_lib.check(base, args.task)
        except ValueError as error:
            raise ValueError(f"--config {args.config}: {error}") from None
    overrides: dict[str, Any] = {}
    for item in args.sets:
        key, value = _key_value("--set", item)
        if key.count(".") != 1:
            raise ValueError(f"--set {item!r}: the key must be section.key, e.g. ball.radius_mm")
        if isinstance(value, (list, dict)):
            raise ValueError(f"--set {item!r}: config values are numbers, booleans or words, not {type(value).__name__}s")
        try:
            config_lib.check(config_lib.merge(base, {key: value}), args.task)
        except ValueError as error:
            raise ValueError(f"--set {item}: {error}") from None
        overrides[key] = value
    return overrides


_SETTING_FLAGS = {
    "features": "features", "tilings": "num_tilings", "tiles_per_dim": "tiles_per_dim", "memory_size": "memory_size",
    "alpha": "alpha", "lambda_": "lambda", "gamma": "gamma", "trace": "trace", "exploration": "exploration",
    "epsilon": "epsilon_start", "epsilon_decay": "epsilon_decay", "epsilon_min": "epsilon_min",
    "temperature": "temperature_start", "temperature_decay": "temperature_decay", "initial_weight": "initial_weight",
}


def _flag_of(message: str, args: argparse.Namespace) -> str:
    """"--alpha -1: " when the core's message names a setting the user gave by its flag."""
    for attr, name in _SETTING_FLAGS.items():
        value = getattr(args, attr)
        if value is not None and (f".{name} " in message or f" {name} " in message or message.startswith(f"{name} ")):
            text = ",".join(map(str, value)) if isinstance(value, list) else value
            return f"--{attr.rstrip('_').replace('_', '-')} {text}: "
    return ""


def _agent_settings(args: argparse.Namespace) -> dict[str, Any]:
    from splkeeper.agents import task_settings

    settings = {name: getattr(args, attr) for attr, name in _SETTING_FLAGS.items() if getattr(args, attr) is not None}
    for item in args.agent_sets:
        key, value = _key_value("--agent-set", item)
        try:
            task_settings(args.task, {key: value})
        except (ValueError, TypeError) as error:
            raise ValueError(f"--agent-set {item}: {error}") from None
        settings[key] = value
    try:
        task_settings(args.task, settings)
    except (ValueError, TypeError) as error:
        raise ValueError(f"agent settings: {error}") from None
    return settings


def _free_name(root: Path, name: str) -> str:
    """`name`, or `name-2`, `name-3`, ... when two runs start within the same second."""
    candidate, n = name, 1
    while (root / candidate).exists():
        n += 1
        candidate = f"{name}-{n}"
    return candidate


def cmd_train(args: argparse.Namespace) -> int:
    from splkeeper import config as config_lib
    from splkeeper.agents import run_native
    from splkeeper.agents.native import LEARNED
    from splkeeper.experiments import runs
    from splkeeper.experiments.train import TrainSpec, train

    if args.agent not in LEARNED[args.task]:
        raise ValueError(f"--agent {args.agent} cannot be trained on {args.task} (choose from {', '.join(LEARNED[args.task])})")
    _check_preset(args.preset)
    overrides = _config_overrides(args)
    settings = _agent_settings(args)
    spec = TrainSpec(
        task=args.task, agent=args.agent, preset=args.preset, config_file=args.config, overrides=overrides or None,
        settings=settings or None, episodes=args.episodes, seeds=args.seeds, seed=args.seed,
        max_episode_steps=args.max_episode_steps, threads=args.threads,
    )
    # One one-step episode checks the learner's numeric settings in the core before a run folder
    # exists, so a bad --alpha leaves nothing behind.
    resolved = config_lib.resolve(spec.preset, spec.config_file, spec.overrides)
    try:
        run_native(spec.task, spec.agent, config=resolved, settings=spec.settings, episodes=1, seeds=1,
                   seed=spec.seed, max_episode_steps=1, threads=1)
    except ValueError as error:
        raise ValueError(f"{_flag_of(str(error), args)}{error}") from None
    root = Path(args.runs_dir)
    if args.name is None:
        name = _free_name(root, runs.run_name(spec.task, spec.agent, spec.seed))
    else:
        name = args.name
        if (root / name).exists():
            raise ValueError(f"--name {name}: run folder {str(root / name)!r} exists already; choose another --name")
    run_dir = train(
        spec, runs_root=root, name=name, evaluate=not args.no_eval, eval_episodes=args.eval_episodes,
        plot=not args.no_plot, progress=not args.quiet, stream=sys.stderr,
    )
    print(run_dir)
    if not args.quiet:
        print()
        print(run_report(run_dir))
    return EXIT_OK


def training_lines(task: str, agent: str, training: dict) -> list[str]:
    """The learning figures of a run: the last 100 episodes against the baselines on them."""
    from splkeeper.experiments.compare import gap_closed, ordered

    count = training.get("last_episodes")
    if not count:
        return ["no finished episodes"]
    lines = [
        f"last {count} episodes: mean reward per episode {training['last_mean_reward']:.3f} "
        f"(first {count}: {training['first_mean_reward']:.3f}), reward per step {training['last_reward_per_step']:.3f}"
    ]
    baselines = training.get("baselines", {})
    if baselines:
        figures = ", ".join(
            f"{name} {baselines[name]['last_mean_reward']:.3f}/{baselines[name]['last_reward_per_step']:.3f}"
            for name in ordered(task, baselines) if baselines[name].get("last_mean_reward") is not None
        )
        lines.append(f"  hand-coded keepers on the same episodes (mean reward / per step): {figures}")
    if task == "catch" and "model_based" in baselines and baselines["model_based"].get("last_reward_per_step"):
        rule = baselines["model_based"]["last_reward_per_step"]
        lines.append(f"  learned per-step reward = {100 * training['last_reward_per_step'] / rule:.1f} % of the model-based rule's")
    if task == "position" and {"random", "geometric"} <= set(baselines):
        share = gap_closed(training["last_mean_reward"], baselines["random"]["last_mean_reward"],
                           baselines["geometric"]["last_mean_reward"])
        if math.isfinite(share):
            lines.append(f"  {agent} closes {100 * share:.1f} % of the random -> geometric gap")
    return lines


def run_report(run_dir: Path) -> str:
    """What `train` prints at the end: budget, learning figures and the evaluation table."""
    from splkeeper.experiments import metrics as metrics_lib
    from splkeeper.experiments import runs
    from splkeeper.experiments.compare import policies_table

    info = runs.read_json(run_dir / runs.RUN_FILE)
    completed = info.get("completed", [])
    lines = [
        f"{info['task']}/{info['agent']}: {len(completed)} seeds x {info['episodes']} episodes, "
        f"{info.get('steps', 0):,} decisions in {info.get('elapsed_s', float('nan')):.1f} s ({info['status']})"
    ]
    summary_path = run_dir / runs.SUMMARY_FILE
    if summary_path.is_file():
        summary = runs.read_json(summary_path)
        lines += training_lines(info["task"], info["agent"], summary["training"])
        evaluation = summary["evaluation"]
        lines.append("")
        lines.append(
            f"evaluation: {evaluation['episodes']} fresh episodes x {evaluation['seeds']} seeds per keeper, "
            f"seed {evaluation['seed']} (same scenarios for every row)"
        )
        lines.append(policies_table(info["task"], evaluation["policies"]))
    else:
        columns, done = runs.read_episodes_csv(run_dir / runs.EPISODES_FILE)
        count = int(min(100, done.min())) if done.size else 0
        if count:
            first = int(done.min()) - count
            last = {name: values[:, first:first + count] for name, values in columns.items()}
            lines.append(
                f"last {count} episodes: mean reward per episode {float(_nanmean(last['mean_reward'])):.3f}, "
                f"reward per step {metrics_lib.reward_per_step(last):.3f}"
            )
        lines.append(f"not evaluated: run `splkeeper evaluate {run_dir}`")
    return "\n".join(lines)


def _nanmean(values) -> float:
    import numpy as np

    return float(np.nanmean(values))


def cmd_evaluate(args: argparse.Namespace) -> int:
    from splkeeper.experiments import runs
    from splkeeper.experiments.compare import policies_table
    from splkeeper.experiments.evaluate import evaluate_run

    summary = evaluate_run(args.run, episodes=args.episodes, seed=args.seed)
    if args.json:
        print((Path(args.run) / runs.SUMMARY_FILE).read_text(encoding="utf-8"), end="")
        return EXIT_OK
    evaluation = summary["evaluation"]
    print(
        f"{summary['run']} ({summary['task']}/{summary['agent']}): {evaluation['episodes']} fresh episodes x "
        f"{evaluation['seeds']} seeds per keeper, seed {evaluation['seed']} (same scenarios for every row)"
    )
    print(policies_table(summary["task"], evaluation["policies"]))
    if summary["task"] == "catch":
        learned = evaluation["policies"]["learned"]
        print(f"{int(learned['shots'])} shots, {int(learned['shots_on_target'])} on target; save_rate is over shots on target")
    print(f"written: {Path(args.run) / runs.SUMMARY_FILE}")
    return EXIT_OK


def cmd_compare(args: argparse.Namespace) -> int:
    from splkeeper.experiments.compare import compare_runs, comparison_table

    comparison = compare_runs(args.runs, episodes=args.episodes, seed=args.seed)
    for note in comparison["notes"]:
        print(f"note: {note}", file=sys.stderr)
    if args.json:
        from splkeeper.experiments.compare import to_json

        print(to_json(comparison))
        return EXIT_OK
    print(
        f"{comparison['task']}: {comparison['episodes']} episodes x {comparison['seeds']} seeds per keeper, "
        f"seed {comparison['seed']}, scenarios of {comparison['config_from']}"
    )
    print(comparison_table(comparison, markdown=args.markdown))
    return EXIT_OK


def cmd_plot(args: argparse.Namespace) -> int:
    from splkeeper.experiments.plotting import plot_run

    print(plot_run(args.run, smooth=args.smooth))
    return EXIT_OK


def cmd_render(args: argparse.Namespace) -> int:
    from splkeeper.experiments.render_run import render_run

    result = render_run(
        args.run, episodes=args.episodes, seed=args.seed, out=args.out, seed_index=args.seed_index,
        fps=args.fps, max_steps=args.max_steps, every=args.every,
    )
    for i, episode in enumerate(result["episodes"], 1):
        print(f"episode {i}: {episode['outcome']} after {episode['steps']} decisions, return {episode['return']:+.2f}",
              file=sys.stderr)
    print(result["path"])
    return EXIT_OK


def cmd_reproduce(args: argparse.Namespace) -> int:
    from splkeeper.experiments import reproduce as reproduce_lib

    kwargs = {}
    if args.render_episodes is not None:
        kwargs["render_episodes"] = args.render_episodes
    if args.budget_s is not None:
        kwargs["budget_s"] = args.budget_s
    result = reproduce_lib.reproduce(
        args.out, seeds=args.seeds, episodes=args.episodes, threads=args.threads, eval_episodes=args.eval_episodes,
        decentralized=args.decentralized, command=" ".join(["splkeeper", *sys.argv[1:]]) if sys.argv else None,
        **kwargs,
    )
    print(result["summary_text"])
    print(result["report"])
    return EXIT_OK


def cmd_presets(args: argparse.Namespace) -> int:
    from importlib import resources

    from splkeeper import config as config_lib

    names = config_lib.presets()
    if args.show is not None:
        if args.show not in names:
            raise ValueError(f"--show {args.show!r} is unknown (known presets: {', '.join(names)})")
        print(f"# preset {args.show!r}, resolved over the paper preset\n")
        print(config_lib.to_toml(config_lib.load_preset(args.show)), end="")
        return EXIT_OK
    for name in names:
        text = resources.files("splkeeper.scenarios").joinpath(f"{name}.toml").read_text(encoding="utf-8")
        comment = []
        for line in text.splitlines():
            if not line.startswith("#"):
                break
            comment.append(line.lstrip("#").strip())
        about = " ".join(comment)
        about = about.split(": ", 1)[1] if about.startswith("The `") and ": " in about else about
        about = about.split(". ")[0].rstrip(".")
        print(f"{name:8s} {about}")
    print("\nshow one as TOML: splkeeper presets --show NAME")
    return EXIT_OK


# ---------------------------------------------------------------------------------------------
# Entry point
# ---------------------------------------------------------------------------------------------


def _raise_interrupt(signum, frame):  # noqa: ARG001 - signal handler signature
    # An exception instance (Python's own SIGINT handler raises the bare class from C): the
    # native trainer hands its finished episodes to the exception it sees, and the name of the
    # signal tells 130 (SIGINT) from 143 (SIGTERM).
    raise KeyboardInterrupt(f"signal {signum}")


def main(argv: Sequence[str] | None = None) -> int:
    """Runs one command; returns the exit code (see the module docstring)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    previous = {}
    # Signals already ignored (e.g. SIGINT of a background job) stay ignored.
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        previous[signal.SIGINT] = signal.signal(signal.SIGINT, _raise_interrupt)
    if signal.getsignal(signal.SIGTERM) == signal.SIG_DFL:
        previous[signal.SIGTERM] = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        return args.handler(args)
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt as error:
        sigterm = str(error) == f"signal {int(signal.SIGTERM)}"
        print(f"\n{'stopped by SIGTERM' if sigterm else 'interrupted'}", file=sys.stderr)
        return EXIT_SIGTERM if sigterm else EXIT_SIGINT
    except BrokenPipeError:  # e.g. `splkeeper presets | head -1`
        sys.stderr.close()
        return EXIT_OK
    except OSError as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_FAILURE
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


if __name__ == "__main__":
    sys.exit(main())
