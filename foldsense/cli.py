"""The ``foldsense`` command line. Each subcommand parses its flags and calls a library function."""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

from . import __version__
from .depth import BAND_ORIENTATIONS, DepthParams
from .errors import FoldsenseError

__all__ = ["main", "build_parser", "write_scenes", "scene_option"]

# SceneConfig fields the command line does not change through --scene: its own flags set them
# (--folds) or they are no single value (the camera, the sensor model)
_NOT_SCENE_OPTIONS = ("n_folds", "intrinsics", "sensor")


def scene_option(text: str) -> tuple:
    """``FIELD=VALUE`` for one :class:`~foldsense.synth.SceneConfig` field, parsed by the field's
    type: a number, true / false, or comma-separated values for a range or a list of garment types.
    Raises ``argparse.ArgumentTypeError`` naming the problem."""
    from dataclasses import fields

    from .synth import SceneConfig

    name, sep, value = text.partition("=")
    name, value = name.strip(), value.strip()
    defaults = {f.name: getattr(SceneConfig(), f.name) for f in fields(SceneConfig) if f.name not in _NOT_SCENE_OPTIONS}
    if not sep or name not in defaults:
        raise argparse.ArgumentTypeError(f"{text!r}: expected FIELD=VALUE with FIELD one of {', '.join(defaults)}")
    default = defaults[name]
    try:
        if isinstance(default, bool):
            if value.lower() not in ("true", "false", "1", "0", "yes", "no"):
                raise ValueError(f"{value!r} is not true or false")
            parsed = value.lower() in ("true", "1", "yes")
        elif isinstance(default, (int, float)):
            parsed = type(default)(value)
        elif all(isinstance(v, str) for v in default):
            parsed = tuple(v.strip() for v in value.split(",") if v.strip())
        else:
            parsed = tuple(float(v) for v in value.split(","))
            if len(parsed) != len(default) or parsed[0] > parsed[1]:
                raise ValueError(f"{name} is a range MIN,MAX, got {value!r}")
        replace(SceneConfig(), **{name: parsed})  # the config's own checks (garment types, ...)
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"{text!r}: {err}") from None
    return name, parsed


def _drawn_otherwise(config, n_folds: int, options: list):
    """``config`` (or the default scenes of ``n_folds`` folds) with the ``--scene`` options set,
    said on stdout; ``config`` itself without options."""
    if not options:
        return config
    from .synth import SceneConfig

    print("Scenes drawn with " + ", ".join(f"{k} = {v}" for k, v in options) + ".\n")
    return replace(config or SceneConfig(n_folds=n_folds), **dict(options))


def write_scenes(
    out_dir: str | Path,
    *,
    n: int,
    seed: int,
    n_folds: int,
    sequential: bool = False,
    noise_scale: float = 1.0,
    ideal_sensor: bool = False,
    preview: bool = False,
    distance_range: tuple[float, float] | None = None,
    scene_overrides: dict | None = None,
) -> list[Path]:
    """Generate ``n`` scenes with seeds ``seed … seed + n - 1`` into ``out_dir``.

    Each scene is ``scene_s{seed:07d}.npz`` (see :func:`foldsense.synth.save_scene`), with a
    ``.png`` preview beside it when ``preview``. ``scene_overrides`` sets other
    :class:`~foldsense.synth.SceneConfig` fields (after the others). Returns the written ``.npz``
    paths.
    """
    from . import plot
    from .synth import SceneConfig, SensorModel, make_scene, save_scene

    sensor = SensorModel.ideal() if ideal_sensor else SensorModel().scaled(noise_scale)
    config = SceneConfig(n_folds=n_folds, sequential=sequential, sensor=sensor)
    if distance_range is not None:
        config = replace(config, distance_range=tuple(distance_range))
    if scene_overrides:
        config = replace(config, **scene_overrides)
    out = Path(out_dir)
    written = []
    for s in range(seed, seed + n):
        scene = make_scene(s, config)
        path = save_scene(scene, out / f"scene_s{s:07d}.npz")
        if preview:
            plot.write_png(path.with_suffix(".png"), plot.scene_preview(scene))
        written.append(path)
    return written


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="foldsense", description="Fold axes and layers of a garment from one depth image.")
    parser.add_argument("--version", action="version", version=f"foldsense {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="run the pipeline on one synthetic scene and write a picture")
    demo.add_argument("--seed", type=int, default=0, help="scene seed (default 0)")
    demo.add_argument("--folds", type=int, choices=(0, 1, 2), default=1, help="number of folds (default 1)")
    demo.add_argument("--out", type=Path, default=Path("foldsense_demo.png"), help="PNG to write")

    synth = sub.add_parser("synth", help="generate synthetic scenes with ground truth (.npz)")
    synth.add_argument("--n", type=int, default=10, help="number of scenes")
    synth.add_argument("--folds", type=int, choices=(0, 1, 2), default=1)
    synth.add_argument("--seed", type=int, default=0, help="seed of the first scene; scene i uses seed + i")
    synth.add_argument("--out", type=Path, required=True, help="output folder")
    synth.add_argument("--preview", action=argparse.BooleanOptionalAction, default=False, help="write a PNG per scene")
    synth.add_argument("--sequential", action=argparse.BooleanOptionalAction, default=False,
                       help="with two folds, let the second flap fold over the first")
    synth.add_argument("--noise-scale", type=float, default=1.0, help="scale every sensor artefact (default 1)")
    synth.add_argument("--distance", type=float, nargs=2, metavar=("MIN", "MAX"), default=None,
                       help="camera-to-table distance range in metres (default 0.70 1.00)")
    synth.add_argument("--ideal-sensor", action=argparse.BooleanOptionalAction, default=False,
                       help="noise-free depth, every pixel valid")
    synth.add_argument("--scene", type=scene_option, action="append", default=[], metavar="FIELD=VALUE",
                       help="draw the scenes with this SceneConfig field changed (repeatable), e.g. "
                            "flap_fraction=0.47,0.53 or garment_types=towel")

    analyze = sub.add_parser("analyze", help="find the fold axes and layers in a depth file")
    analyze.add_argument("depth_file", type=Path, help=".png (16-bit), .npy or .npz depth image")
    analyze.add_argument("--folds", type=int, default=None, help="number of folds if known (default: unknown)")
    analyze.add_argument("--method", default="graph", help="inference method: graph (default) or dfs")
    analyze.add_argument("--depth-scale", type=float, default=1000.0, help="integer units per metre (1000 = mm, 5000 = TUM)")
    analyze.add_argument("--intrinsics", type=float, nargs=4, metavar=("FX", "FY", "CX", "CY"), default=None,
                         help="the depth camera's pinhole intrinsics in pixels (default: a Kinect's 525 525 319.5 239.5)")
    analyze.add_argument("--bands", choices=BAND_ORIENTATIONS, default=DepthParams().band_orientation,
                         help="which way the sensor's depth bands run, for the depth stage to remove "
                              f"(default {DepthParams().band_orientation})")
    analyze.add_argument("--out", type=Path, default=None, help="overlay picture (PNG)")
    analyze.add_argument("--json", type=Path, default=None, help="result as JSON")
    analyze.add_argument("--mask", type=Path, default=None,
                         help="garment mask (.png or .npy, non-zero = garment) to use instead of the depth segmentation")
    analyze.add_argument("--bin", type=int, default=1, metavar="N",
                         help="average N x N blocks first and work on the binned frame: the intrinsics, the mask and every "
                              "output follow it (without it a frame 960 px or wider is binned inside analyze and the "
                              "outputs mapped back onto its own grid)")

    evaluate = sub.add_parser("evaluate", help="score a stage on held-out synthetic scenes")
    evaluate.add_argument("stage", choices=("depth", "junctions", "pipeline"), help="which stage")
    evaluate.add_argument("--n", type=int, default=100, help="number of scenes (default 100)")
    evaluate.add_argument("--first-seed", type=int, default=None,
                          help="seed of the first scene (default 1000000, the first held-out seed); seeds under 1000000 "
                               "are training seeds, for a validation set (the report says so)")
    evaluate.add_argument("--folds", type=int, choices=(0, 1, 2), default=1)
    evaluate.add_argument("--model", type=Path, default=None,
                          help="junction dictionary folder (default: the forests shipped with the package)")
    evaluate.add_argument("--method", default="dfs",
                          help="pipeline: methods, comma-separated: dfs, graph, graph:SPEC (default dfs)")
    evaluate.add_argument("--unknown-folds", action="store_true", help="pipeline: do not tell analyze the fold count")
    evaluate.add_argument("--true-mask", action="store_true",
                          help="pipeline: give analyze each scene's true garment mask (an ablation of the segmentation)")
    evaluate.add_argument("--distance", type=float, nargs=2, metavar=("MIN", "MAX"), default=None,
                          help="pipeline: the camera's distance above the table in metres (default the generator's 0.7-1.0)")
    evaluate.add_argument("--hard", action="store_true",
                          help="pipeline: the hard scenes (thin fabric 1.5-3 mm, heavy wrinkles, x2 sensor noise, "
                               "10%% missing pixels)")
    evaluate.add_argument("--scene", type=scene_option, action="append", default=[], metavar="FIELD=VALUE",
                          help="pipeline and depth: draw the scenes with this SceneConfig field changed (repeatable; "
                               "after --hard and --distance), e.g. flap_fraction=0.47,0.53 (half folds), "
                               "thickness_range=0.004,0.01, garment_types=towel,tshirt, hems=false")

    train = sub.add_parser("train", help="train the junction dictionary's two forests and the axis SVM from training seeds")
    train.add_argument("--what", choices=("all", "dictionary", "axis", "graph"), default="all",
                       help="which models (default all, in that order: each reads the ones before)")
    train.add_argument("--scenes", type=int, default=1000, help="training scenes per model (default 1000)")
    train.add_argument("--first-seed", type=int, default=None,
                       help="seed of the first training scene (default 0 for the dictionary, 100000 for the axis SVM, "
                            "300000 for the factor graph's edge classifier)")
    train.add_argument("--seed", type=int, default=0, help="the forests' random state (default 0)")
    train.add_argument("--trees", type=int, default=160, help="trees per forest (default 160, as the paper)")
    train.add_argument("--max-depth", type=int, default=20, help="tree depth (default 20, as the paper)")
    train.add_argument("--features", choices=("extended", "paper"), default="extended",
                       help="all junction features (default) or the paper's ten only")
    train.add_argument("--distance", type=float, nargs=2, metavar=("MIN", "MAX"), default=None,
                       help="the training scenes' camera distance above the table (metres; default: the generator's)")
    train.add_argument("--out", type=Path, default=None, help="model folder (default: the package's data/)")
    train.add_argument("--progress", action=argparse.BooleanOptionalAction, default=True)

    stats = sub.add_parser("sensor-stats", help="noise statistics of depth files, to compare with the sensor model")
    stats.add_argument("files", nargs="+", type=Path)
    stats.add_argument("--depth-scale", type=float, default=1000.0, help="integer units per metre (1000 = mm, 5000 = TUM)")
    return parser


def _models_in(folder: Path, axis: bool = True) -> tuple:
    """The junction dictionary and (with ``axis``) the axis SVM in a model folder (None for what it
    lacks: the shipped model stands in), so that each model is trained on the output of the ones
    before it. The SVM being retrained is not read: its old file may hold other features."""
    from .axis import AXIS_MODEL_FILE, AxisModel
    from .dictionary import FOREST_FILES, JunctionDictionary

    dictionary = JunctionDictionary.load(folder) if all((folder / f).is_file() for f in FOREST_FILES.values()) else None
    axis_model = AxisModel.load(folder / AXIS_MODEL_FILE) if axis and (folder / AXIS_MODEL_FILE).is_file() else None
    return dictionary, axis_model


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 2 bad input)."""
    args = build_parser().parse_args(argv)
    try:
        if args.command == "demo":
            from .demo import run_demo

            print(run_demo(args.out, seed=args.seed, n_folds=args.folds).summary)
        elif args.command == "synth":
            if args.n < 1:
                raise SystemExit("foldsense synth: --n must be at least 1")
            paths = write_scenes(
                args.out, n=args.n, seed=args.seed, n_folds=args.folds, sequential=args.sequential,
                noise_scale=args.noise_scale, ideal_sensor=args.ideal_sensor, preview=args.preview,
                distance_range=args.distance, scene_overrides=dict(args.scene),
            )
            print(f"wrote {len(paths)} scene(s) to {args.out}")
        elif args.command == "analyze":
            import json

            from . import plot
            from .analysis import analyze
            from .depth import bin_depth, bin_mask, load_depth, load_mask
            from .types import KINECT, Intrinsics

            mask = None if args.mask is None else load_mask(args.mask)
            depth = load_depth(args.depth_file, depth_scale=args.depth_scale)
            intrinsics = KINECT
            if args.intrinsics is not None:
                fx, fy, cx, cy = args.intrinsics
                intrinsics = Intrinsics(fx=fx, fy=fy, cx=cx, cy=cy, width=depth.shape[1], height=depth.shape[0])
            if args.bin != 1:
                shape = depth.shape
                depth, intrinsics = bin_depth(depth, args.bin, intrinsics=intrinsics, depth_scale=args.depth_scale)
                if mask is not None:
                    mask = bin_mask(mask, args.bin, shape=shape)
                print(f"binned {shape[1]}x{shape[0]} by {args.bin} to {depth.shape[1]}x{depth.shape[0]}")
            result = analyze(depth, n_folds=args.folds, method=args.method, depth_scale=args.depth_scale,
                             garment_mask=mask, intrinsics=intrinsics,
                             depth_params=DepthParams(band_orientation=args.bands))
            if args.out is not None:
                plot.write_png(args.out, plot.analysis_overlay(result))
            if args.json is not None:
                args.json.parent.mkdir(parents=True, exist_ok=True)
                tmp = args.json.with_name(args.json.name + ".part")
                tmp.write_text(json.dumps(result.to_dict(), indent=1))
                tmp.replace(args.json)
            print(repr(result))
            for axis, p in zip(result.axes, result.axis_probability, strict=True):
                print(f"axis ({axis[0][0]:.0f}, {axis[0][1]:.0f}) -> ({axis[1][0]:.0f}, {axis[1][1]:.0f}) px, p = {p:.2f}")
        elif args.command == "evaluate":
            from .evaluate import EVAL_SEEDS, evaluate_depth, evaluate_junctions

            first_seed = EVAL_SEEDS.start if args.first_seed is None else args.first_seed
            if args.stage == "pipeline":
                from .evaluate import evaluate_methods, hard_config, paired_markdown, side_by_side_markdown

                methods = tuple(m.strip() for m in args.method.split(",") if m.strip())
                config = hard_config(args.folds) if args.hard else None
                if args.distance is not None:
                    from .synth import SceneConfig

                    config = replace(config or SceneConfig(n_folds=args.folds), distance_range=tuple(args.distance))
                    low, high = config.distance_range
                    print(f"Cameras {low:.2f}-{high:.2f} m above the table.\n")
                config = _drawn_otherwise(config, args.folds, args.scene)
                reports = evaluate_methods(args.n, methods=methods, n_folds=args.folds, unknown_folds=args.unknown_folds,
                                           first_seed=first_seed, config=config, true_mask=args.true_mask)
                for report in reports.values():
                    print(report.markdown())
                    print()
                if len(reports) > 1:
                    print(side_by_side_markdown(reports))
                    print()
                    print(paired_markdown(reports))
            elif args.stage == "depth":
                config = _drawn_otherwise(None, args.folds, args.scene)
                print(evaluate_depth(args.n, n_folds=args.folds, first_seed=first_seed, config=config).markdown())
            else:
                from .dictionary import JunctionDictionary

                model = JunctionDictionary.load(args.model) if args.model else None
                print(evaluate_junctions(args.n, first_seed=first_seed, dictionary=model).markdown())
        elif args.command == "train":
            from .training import AxisTrainingConfig, TrainingConfig, train_axis_model, train_dictionary

            out = args.out or Path(__file__).resolve().parent / "data"
            distance = {} if args.distance is None else {"distance_range": tuple(args.distance)}
            if args.what in ("all", "dictionary"):
                config = TrainingConfig(scenes=args.scenes, first_seed=0 if args.first_seed is None else args.first_seed,
                                        seed=args.seed, n_estimators=args.trees, max_depth=args.max_depth,
                                        features=args.features, **distance)
                forests = train_dictionary(config, out, progress=args.progress)
                for name, forest in forests.items():
                    print(f"{name}: {forest.n_trees} trees, {len(forest.feature)} nodes, "
                          f"{forest.metadata['training_rows']} training orderings -> {out}")
            if args.what in ("all", "axis"):
                # the SVM reads the forests' output, so it is trained after them, on other seeds
                axis_config = AxisTrainingConfig(scenes=args.scenes, seed=args.seed,
                                                 first_seed=100_000 if args.first_seed is None else args.first_seed,
                                                 **distance)
                dictionary, _ = _models_in(out, axis=False)
                model = train_axis_model(axis_config, out, progress=args.progress, dictionary=dictionary)
                print(f"axis SVM: C = {model.metadata['best_C']}, cross-validated F1 {model.metadata['cv_f1']:.3f}, "
                      f"{model.metadata['candidates']} candidates ({model.metadata['true_axes']} axes) -> {out}")
            if args.what in ("all", "graph"):
                from .training import GraphTrainingConfig, train_edge_model

                graph_config = GraphTrainingConfig(scenes=args.scenes,
                                                   first_seed=300_000 if args.first_seed is None else args.first_seed,
                                                   **distance)
                # the edge features read the forests and the SVM
                dictionary, axis_model = _models_in(out)
                edge_model = train_edge_model(graph_config, out, progress=args.progress, dictionary=dictionary,
                                              axis_model=axis_model)
                print(f"edge classifier: {edge_model.metadata['edges']} edges, training accuracy "
                      f"{edge_model.metadata['train_accuracy']:.3f} -> {out}")
        elif args.command == "sensor-stats":
            from .depth import load_depth, prepare_depth
            from .synth import sensor_statistics

            for path in args.files:
                st = sensor_statistics(prepare_depth(load_depth(path, depth_scale=args.depth_scale)))
                print(path.name, " ".join(f"{k}={v:.4g}" for k, v in st.items()))
    except FoldsenseError as exc:
        print(f"foldsense: {exc}", file=sys.stderr)
        return 2
    return 0

