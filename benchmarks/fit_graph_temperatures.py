"""Score the factor graph's temperatures (``graphs/*.toml``: ``marginal_temperature``, ``evidence_temperature``).

    python benchmarks/fit_graph_temperatures.py [--n 100] [--spec full] [--families]

Training seeds 470,000– (one fold) and 471,000– (two folds), apart from every trained model's
(dictionary 0–999, axis SVM 100,000–100,999, edge classifier 300,000–300,999) and from the
evaluation seeds. Prints, per marginal temperature T, the labels' mean negative log-likelihood,
their Brier score and the ECE of P(upper); per evidence temperature β, the share of scenes whose
chosen axes are all right (:func:`foldsense.training.fit_graph_temperatures`). With ``--families``
instead: the ECE, Brier score (at the spec's T) and axes right (at its β) over the grid of
continuity × triad temperatures {1, 0.5, 0.25} × {1, 0.5}.
"""

from __future__ import annotations

import argparse
import itertools
from dataclasses import replace

from foldsense.graph import load_spec
from foldsense.training import fit_graph_temperatures


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=100, help="scenes per fold count")
    parser.add_argument("--spec", default="full")
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=False)
    parser.add_argument("--families", action="store_true", help="the continuity x triad temperature grid")
    args = parser.parse_args()
    seeds = {1: range(470_000, 470_000 + args.n), 2: range(471_000, 471_000 + args.n)}
    if args.families:
        base = load_spec(args.spec)
        t, beta = base.marginal_temperature, base.evidence_temperature
        for c, tri in itertools.product((1.0, 0.5, 0.25), (1.0, 0.5)):
            spec = replace(base, continuity_temperature=c, triad_temperature=tri)
            fit = fit_graph_temperatures(seeds, spec=spec, grid=(t,), beta_grid=(beta,), progress=args.progress)
            print(f"  continuity {c:4.2f}  triads {tri:3.1f}   ECE P(upper) {fit['ece_upper'][t]:.3f}   "
                  f"Brier {fit['brier'][t]:.4f}   every axis right {fit['axes_right'][beta]:.3f}", flush=True)
        return
    fit = fit_graph_temperatures(seeds, spec=args.spec, progress=args.progress)
    print(f"{fit['scenes']} scenes, {fit['edges']} edges ({fit['clamped_wrong']} with P(true label) < 1e-6 at T = 1), "
          f"seeds {fit['seeds']}")
    for t, nll in fit["nll"].items():
        print(f"  T = {t:4.1f}   NLL {nll:7.3f}   Brier {fit['brier'][t]:.4f}   ECE P(upper) {fit['ece_upper'][t]:.3f}")
    for beta, right in fit["axes_right"].items():
        print(f"  beta = {beta:4.2f}   scenes with every axis right {right:.3f}")
    print(f"best: {fit['best']}")


if __name__ == "__main__":
    main()
