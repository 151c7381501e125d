"""The ``cmaplan`` command line."""

from __future__ import annotations

import argparse
import sys

from .limits import MAX_PLAN_SECONDS, check_max_iterations, check_seed, check_time_limit


def _tasks() -> tuple[str, ...]:
    """The shipped tasks with a default scene (demo, generate and bench take them by name)."""
    from .scene import shipped_scenes
    from .task import shipped_tasks

    return tuple(t for t in shipped_tasks() if f"{t}_default" in shipped_scenes())


def _demo(args: argparse.Namespace) -> int:
    from .demo import run_demo

    check_seed(args.seed, "--seed")
    check_time_limit(args.time_limit, "--time-limit")
    out = args.out or f"reports/demo{'' if args.task == 'pour' else '_' + args.task}"
    return run_demo(
        seed=args.seed, out=out, time_limit=args.time_limit, gui=args.gui, task=args.task, robot=args.robot
    )


def _simulate(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .files import write_json_atomically
    from .planning import load_plan
    from .simulation import SimulationSettings

    if args.seed is not None:
        check_seed(args.seed, "--seed")
    if args.video is not None:
        from .animation import check_animation_path
        from .render import Camera

        check_animation_path(args.video)  # before the simulation, not after it
        Camera(width=args.width, height=args.height).check()
    plan = load_plan(args.plan)
    if len(plan.trajectory) < 2:
        raise ValueError(f"{args.plan}: the plan ({plan.status}) has no trajectory to execute")
    problem = _checked_plan_problem(plan, args.ignore_scene_change)
    settings = SimulationSettings(seed=plan.seed if args.seed is None else args.seed)
    result = _execute(plan, problem, settings, args)
    beads, task = result.beads, problem.task
    print(
        f"cmaplan simulate: {plan.method} plan ({plan.status}), executed {result.execution_seconds:.2f} s: "
        f"{beads.target} of {beads.total} beads in the {task.target.name}, {beads.tool} in the "
        f"{task.tool.name}, {beads.elsewhere} elsewhere; {result.delivered} delivered "
        f"({task.success.measure}, success from {task.success.min_beads})"
    )
    if result.contacts:
        print(f"  contacts: {', '.join(result.contacts)}")
    if args.out:
        write_json_atomically(Path(args.out), result.to_document(str(args.plan)))
        print(f"  result written to {args.out}")
    for kind, path in (("recording", args.record), ("animation", args.video)):
        if path:
            print(f"  {kind} written to {path}")
    return 0


def _execute(plan, problem, settings, args: argparse.Namespace):
    """Run a plan in physics (``--gui``: in a window), with progress; record it when ``--record`` or
    ``--video`` asks, and write them."""
    import numpy as np

    from . import animation, render
    from .planning import METHOD_LABELS
    from .progress import Progress
    from .recording import Recorder, write_recording
    from .simulation import ActionSimulation

    recorded = args.record is not None or args.video is not None
    trajectory = plan.trajectory
    with ActionSimulation(problem, settings, gui=args.gui, meshes=args.gui or args.video is not None) as sim:
        recorder = Recorder(sim) if recorded else None
        total = round(float(trajectory.duration) + settings.hold_after + settings.settle_after, 1)
        bar = Progress(total, unit="s simulated", what="  executing:")

        def on_step(t: float) -> None:
            if recorder is not None:
                recorder(t)
            bar.update(round(t, 1))

        result = sim.execute(trajectory, on_step=on_step)
        bar.update(total)
        if recorder is None:
            return result
        tool_path = np.asarray(problem.robot.tool_poses(np.asarray(trajectory.positions)))[:, :3, 3]
        recording = recorder.recording(
            trajectory, plan.handover, plan.method, plan.scene_file, plan.fingerprint, tool_path
        )
        if args.record:
            write_recording(args.record, recording)
        if args.video:
            camera = render.animation_camera(problem.scene, args.width, args.height)
            frames = Progress(len(animation.frame_times(recording)), unit="frames", what="  rendering:")
            title = METHOD_LABELS[plan.method]
            animation.animate(sim, recording, args.video, camera, title, on_frame=frames.advance)
    return result


def _checked_plan_problem(plan, ignore_scene_change: bool):
    """The resolved scene of a plan file, after checking that the scene, its task and its
    demonstration are those the plan was made for (unless ``ignore_scene_change``: then a warning)
    and that the plan is valid in its collision world (validate_trajectory)."""
    from . import _core
    from .planning import fingerprint_changes, plan_validation_settings
    from .problem import load_problem
    from .world import collision_world

    problem = load_problem(plan.scene_file)
    if plan.fingerprint is None:
        changed = f"a version {plan.version} plan file carries no fingerprint of its scene"
    else:
        names = fingerprint_changes(plan.fingerprint, problem.scene, problem.task)
        changed = f"the {' and '.join(names)} changed since planning" if names else None
    if changed and not ignore_scene_change:
        raise ValueError(
            f"{plan.path}: {changed} ({plan.scene_file}): plan it again, or pass --ignore-scene-change "
            "to run it in the scene as it is now"
        )
    if changed:
        print(f"cmaplan simulate: warning: {plan.path}: {changed}; running it anyway", file=sys.stderr)
    if plan.trajectory.dof != problem.robot.dof:
        raise ValueError(
            f"{plan.path}: expected positions of the scene's {problem.robot.dof} robot joints, "
            f"found {plan.trajectory.dof} per sample"
        )
    settings = plan_validation_settings(problem.task, plan.handover)
    report = _core.validate_trajectory(collision_world(problem), plan.trajectory, settings)
    if not report:
        shown = "; ".join(report.problems[:3])
        more = f"; and {report.problem_count - 3} more" if report.problem_count > 3 else ""
        raise ValueError(f"{plan.path}: the plan is not valid in its scene {plan.scene_file}: {shown}{more}")
    return problem


def _executor(args: argparse.Namespace):
    """The executor of ``--executor``, ``--address`` and ``--workers``."""
    from .executors import make_executor

    if args.address is not None and args.executor != "ray":
        raise ValueError("--address: the address of a Ray cluster, for --executor ray")
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers: expected workers >= 1, got {args.workers}")
    try:
        return make_executor(args.executor, args.workers, args.address)
    except ImportError as error:
        raise ValueError(str(error)) from None


def _robot_help() -> str:
    from . import _core

    shipped = ", ".join(_core.RobotModel.builtin_names())
    return f"another robot for the scenes: a shipped robot ({shipped}) or a URDF file's path"


def _bench(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .benchmark import BenchmarkConfig, run_benchmark, scene_files
    from .report import table_one, table_one_markdown, write_report

    generated = {
        "levels": args.levels,
        "count": args.count,
        "scene_seed": args.scene_seed,
        "family": args.family,
    }
    if args.scenes is not None:
        given = [f"--{name.replace('_', '-')}" for name, value in generated.items() if value is not None]
        if given:
            raise ValueError(f"{', '.join(given)}: for generated scenes, not with --scenes")
    # Unset options keep the configuration's defaults; --workers 0 is an error for check() to report.
    options = {name: value for name, value in generated.items() if value is not None}
    if "levels" in options:
        options["levels"] = tuple(options["levels"])
    if args.workers is not None:
        options["workers"] = args.workers
    if args.methods is not None:
        options["methods"] = tuple(args.methods)
    config = BenchmarkConfig(
        task=args.task,
        scenes=args.scenes,
        seed=args.seed,
        time_limit=args.time_limit,
        max_iterations=args.max_iterations,
        robot=args.robot,
        **options,
    )
    config.check()
    out = Path(args.out)
    runs = out / "runs.jsonl"
    task = config.task or "the scenes' own task"
    if config.scenes is not None:
        scenes = f"{len(scene_files(config.scenes))} scene files in {config.scenes}"
    else:
        family = "" if config.family == "scattered" else f" ({config.family})"
        scenes = f"{len(config.levels)} levels x {config.count} scenes{family}"
    with _executor(args) as executor:
        print(
            f"cmaplan bench: {task}: {scenes} x {len(config.methods)} methods on {executor.describe()}; "
            f"records in {runs}"
        )
        try:
            records = run_benchmark(config, runs, progress=not args.quiet, executor=executor)
        except KeyboardInterrupt:
            print(
                f"\ncmaplan bench: interrupted; finished runs are in {runs}: run the same command to resume",
                file=sys.stderr,
            )
            return 130
    written = write_report(runs, out, pictures=not args.no_picture)
    print(table_one_markdown(table_one(records)))
    print(f"  report written to {out}/: {', '.join(Path(p).name for p in written.values())}")
    return 0


def _report(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .report import write_report

    out = args.out or str(Path(args.runs).parent)
    written = write_report(
        args.runs,
        out,
        allow_partial_tail=args.allow_partial,
        on_warning=lambda warning: print(f"cmaplan report: warning: {warning}", file=sys.stderr),
        pictures=not args.no_picture,
    )
    print(f"cmaplan report: {', '.join(Path(p).name for p in written.values())} written to {out}/")
    return 0


def _replay(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .replay import write_replay

    out = Path(args.out) if args.out else Path(args.recording).with_suffix(".html")
    path = write_replay(args.recording, out, ignore_scene_change=args.ignore_scene_change)
    print(f"cmaplan replay: {path} ({path.stat().st_size / 1e6:.1f} MB): open it in a browser")
    return 0


def _render(args: argparse.Namespace) -> int:
    from .render import render_scene, scene_camera
    from .scene import load_scene

    scene = load_scene(args.scene)
    camera = scene_camera(scene, width=args.width, height=args.height)
    path = render_scene(scene, args.out, camera)
    print(f"cmaplan render: {path}")
    return 0


def _plan(args: argparse.Namespace) -> int:
    from .files import write_json_atomically
    from .planning import build_problem, default_planner_settings, plan, plan_fingerprint, result_to_dict
    from .problem import load_problem

    check_seed(args.seed, "--seed")
    check_time_limit(args.time_limit, "--time-limit")
    from . import _core

    if not 0 <= args.threads <= _core.MAX_SAMPLER_THREADS:
        raise ValueError(
            f"--threads: expected 0 (one per core) to {_core.MAX_SAMPLER_THREADS}, got {args.threads}"
        )
    problem = load_problem(args.scene)
    setup = build_problem(problem)
    if args.time_limit >= 2.0:  # a plan that may take a while says so
        from .progress import say

        say(f"cmaplan plan: planning {args.scene} with {args.method} (at most {args.time_limit:g} s)")
    settings = default_planner_settings(setup.task)
    settings.threads = args.threads
    result = plan(setup, args.method, seed=args.seed, time_limit=args.time_limit, settings=settings)
    stats = result.stats
    print(
        f"cmaplan plan: {args.method}: {result.status.label} in {stats['total_seconds']:.3f} s: "
        f"{result.message}"
    )
    if args.out:
        from pathlib import Path

        # The scene's absolute path: `cmaplan simulate` finds it from any folder.
        scene_file = str(Path(args.scene).resolve())
        fingerprint = plan_fingerprint(problem.scene, problem.task)
        write_json_atomically(Path(args.out), result_to_dict(result, args.method, scene_file, fingerprint))
        print(f"  plan written to {args.out}")
    return 0 if result.solved else 3


def _plan_batch(args: argparse.Namespace) -> int:
    from collections import Counter

    from .batch import INDEX_NAME, batch_scenes, plan_batch

    check_seed(args.seed, "--seed")
    check_time_limit(args.time_limit, "--time-limit")
    check_max_iterations(args.max_iterations, "--max-iterations")
    scenes = batch_scenes(args.scenes)
    with _executor(args) as executor:
        print(
            f"cmaplan plan-batch: {args.method}: {len(scenes)} scenes on {executor.describe()}; "
            f"plans in {args.out}"
        )
        try:
            index = plan_batch(
                scenes,
                args.out,
                method=args.method,
                seed=args.seed,
                time_limit=args.time_limit,
                max_iterations=args.max_iterations,
                executor=executor,
                progress=not args.quiet,
            )
        except KeyboardInterrupt:
            print(
                f"\ncmaplan plan-batch: interrupted; the plans so far are listed in {args.out}/{INDEX_NAME}",
                file=sys.stderr,
            )
            return 130
    counts = Counter(entry["status"] for entry in index["plans"])
    summary = ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
    print(f"  {summary} in {index['wall_seconds']:.1f} s; index written to {args.out}/{INDEX_NAME}")
    return 0 if counts["solved"] == len(index["plans"]) else 3


def _generate(args: argparse.Namespace) -> int:
    from .generate import write_scenes

    paths = write_scenes(
        args.level, args.count, args.seed, args.out, task=args.task, family=args.family, robot=args.robot
    )
    family = "" if args.family == "scattered" else f" {args.family}"
    print(f"cmaplan generate: {len(paths)} {args.level}{family} {args.task} scenes written to {args.out}")
    return 0


def _executor_options(parser: argparse.ArgumentParser) -> None:
    from .executors import EXECUTORS

    parser.add_argument(
        "--executor",
        choices=EXECUTORS,
        default="local",
        help="where the runs go: worker processes of this machine (local, the default) or a Ray cluster "
        "(ray: pip install 'cmaplan[ray]')",
    )
    parser.add_argument(
        "--address",
        help="with --executor ray: the cluster's head (host:port, as `ray start --head` prints it, or auto), "
        "whose CPUs all take runs; without it a Ray cluster of --workers CPUs is started on this machine",
    )
    parser.add_argument(
        "--workers",
        type=int,
        help="worker processes, or the CPUs of a Ray cluster started here (default: the machine's cores)",
    )


def build_parser() -> argparse.ArgumentParser:
    from .planning import METHODS

    robot_help = _robot_help()
    tasks = _tasks()
    parser = argparse.ArgumentParser(prog="cmaplan", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="run the end-to-end demo on a task's default scene")
    demo.add_argument("--task", choices=tasks, default="pour", help="the shipped task to demonstrate")
    demo.add_argument("--seed", type=int, default=0, help="seed of every random choice")
    demo.add_argument(
        "--out", help="folder for the demo's outputs (default: reports/demo, reports/demo_scoop for scooping)"
    )
    demo.add_argument("--time-limit", type=float, default=10.0, help="planning time limit [s], > 0")
    demo.add_argument("--gui", action="store_true", help="show the executions in a pybullet window")
    demo.add_argument("--robot", help=robot_help)
    demo.set_defaults(run=_demo)
    plan = sub.add_parser("plan", help="plan a scene with the hybrid planner or the DMP baseline")
    plan.add_argument("scene", help="scene file (YAML)")
    plan.add_argument("--method", choices=METHODS, default="hybrid")
    plan.add_argument("--seed", type=int, default=0, help="seed of every random choice")
    plan.add_argument("--time-limit", type=float, default=10.0, help="planning time limit [s], > 0")
    plan.add_argument(
        "--threads",
        type=int,
        default=0,
        help="threads that sample transitions (default 0: one per core; the plan is the same on any number)",
    )
    plan.add_argument("--out", help="write the plan as JSON here")
    plan.set_defaults(run=_plan)
    batch = sub.add_parser(
        "plan-batch",
        help="plan many scenes (no simulation): one plan file each and an index, on any executor",
    )
    batch.add_argument("scenes", nargs="+", help="scene files (YAML), or folders of them (read recursively)")
    batch.add_argument("--out", required=True, help="folder for the plan files and index.json")
    batch.add_argument("--method", choices=METHODS, default="hybrid")
    batch.add_argument("--seed", type=int, default=0, help="seed of every random choice, for every scene")
    batch.add_argument(
        "--time-limit", type=float, default=10.0, help="planning time limit per scene [s], > 0"
    )
    batch.add_argument(
        "--max-iterations",
        type=int,
        help="the planner's iteration limit per scene: with a time limit that is not reached, the plans are "
        "the same on any machine and executor (default: the planner's, 200000)",
    )
    batch.add_argument("--quiet", action="store_true", help="no progress bar")
    _executor_options(batch)
    batch.set_defaults(run=_plan_batch)
    gen = sub.add_parser("generate", help="write seeded benchmark scenes of a clutter level")
    gen.add_argument("level", choices=("easy", "medium", "hard"))
    gen.add_argument("--task", choices=tasks, default="pour", help="the shipped task whose scene to vary")
    gen.add_argument("--count", type=int, default=25, help="scenes to write (the paper uses 25)")
    gen.add_argument("--seed", type=int, default=0, help="seed of every random choice")
    gen.add_argument(
        "--family",
        default="scattered",
        help="scene family: scattered (the level's clutter, the default), wall, ring, canopy, beside_tool",
    )
    gen.add_argument("--robot", help=robot_help)
    gen.add_argument("--out", required=True, help="output folder")
    gen.set_defaults(run=_generate)
    sim = sub.add_parser(
        "simulate",
        help="execute a plan file in physics and count the beads delivered (the plan checked against its "
        f"scene first; at most {MAX_PLAN_SECONDS:g} s of motion)",
    )
    sim.add_argument("plan", help="plan file (JSON, from cmaplan plan --out)")
    sim.add_argument("--seed", type=int, help="seed of the bead placement (default: the plan's seed)")
    sim.add_argument("--gui", action="store_true", help="show the execution in a pybullet window")
    sim.add_argument("--out", help="write the simulation result as JSON here")
    sim.add_argument(
        "--record", help="write the execution's states over time here (JSON, for cmaplan replay)"
    )
    sim.add_argument(
        "--video",
        help="write an animation of the execution here: .webp or .gif (animated images), .mp4 (H.264)",
    )
    sim.add_argument("--width", type=int, default=480, help="the animation's width [pixels]")
    sim.add_argument("--height", type=int, default=360, help="the animation's height [pixels]")
    sim.add_argument(
        "--ignore-scene-change",
        action="store_true",
        help="run a plan whose scene, task or demonstration changed since planning (or a version 1 plan "
        "file, which records none of them); the plan must still be valid in the scene as it is now",
    )
    sim.set_defaults(run=_simulate)
    bench = sub.add_parser(
        "bench", help="the paper's benchmark: both methods on generated scenes or scene files, simulated"
    )
    bench.add_argument(
        "--task",
        help="a shipped task (pour, scoop) or a task file, which replaces the scenes' task in every run (the "
        "scenes generated for the shipped task of its tool and target); with --scenes any task replaces "
        "each scene's own (default: pour on generated scenes, each scene's own task on --scenes)",
    )
    bench.add_argument(
        "--scenes",
        help="run on every scene file (*.yaml) in this folder and its sub-folders (level: the sub-folder)",
    )
    bench.add_argument(
        "--levels",
        nargs="+",
        choices=("easy", "medium", "hard"),
        help="clutter levels to generate (default: easy medium hard)",
    )
    bench.add_argument("--count", type=int, help="scenes per level (default 25, as in the paper)")
    bench.add_argument("--scene-seed", type=int, help="seed of the generated scenes (default 0)")
    bench.add_argument("--family", help="scene family of the generated scenes (default: scattered)")
    bench.add_argument("--methods", nargs="+", choices=METHODS, help=f"default: {' '.join(METHODS)}")
    bench.add_argument("--robot", help=robot_help)
    bench.add_argument("--seed", type=int, default=0, help="seed of the planners and the beads")
    bench.add_argument("--time-limit", type=float, default=10.0, help="planning time limit per run [s], > 0")
    bench.add_argument(
        "--max-iterations",
        type=int,
        help="the planner's iteration limit per run: with a time limit that is not reached, a run's record "
        "is the same on any machine and executor (default: the planner's, 200000)",
    )
    _executor_options(bench)
    bench.add_argument("--out", default="reports/bench", help="folder for runs.jsonl and the report")
    bench.add_argument("--quiet", action="store_true", help="no progress bar")
    bench.add_argument(
        "--no-picture",
        action="store_true",
        help="no picture of the worst run in the report (which plans and executes it again)",
    )
    bench.set_defaults(run=_bench)
    rep = sub.add_parser(
        "report", help="Fig. 5, Table I, each scene's outcome and the worst run pictured, from run records"
    )
    rep.add_argument("runs", help="run records (JSON Lines, from cmaplan bench)")
    rep.add_argument("--out", help="output folder (default: the records' folder)")
    rep.add_argument("--allow-partial", action="store_true", help="skip a half-written last line")
    rep.add_argument(
        "--no-picture",
        action="store_true",
        help="no picture of the worst run (which plans and executes it again, seconds to a minute)",
    )
    rep.set_defaults(run=_report)
    replay = sub.add_parser(
        "replay",
        help="a recorded execution (cmaplan simulate --record, cmaplan demo) as one HTML file to open in a "
        "browser: the scene in 3-D over time, the planned tool path drawn",
    )
    replay.add_argument("recording", help="recording file (JSON)")
    replay.add_argument("--out", help="HTML file to write (default: the recording's name with .html)")
    replay.add_argument(
        "--ignore-scene-change",
        action="store_true",
        help="replay a recording whose scene, task or demonstration changed since it was made",
    )
    replay.set_defaults(run=_replay)
    ren = sub.add_parser("render", help="a picture of a scene file")
    ren.add_argument("scene", help="scene file (YAML)")
    ren.add_argument("--out", required=True, help="PNG file to write")
    ren.add_argument("--width", type=int, default=800)
    ren.add_argument("--height", type=int, default=600)
    ren.set_defaults(run=_render)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except (ValueError, OSError) as error:  # bad input, a missing file, a folder that cannot be written
        print(f"cmaplan {args.command}: error: {error}", file=sys.stderr)
        return 1
    except RuntimeError as error:  # the physics server or the planner could not do what was asked
        print(f"cmaplan {args.command}: failed: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"cmaplan {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
