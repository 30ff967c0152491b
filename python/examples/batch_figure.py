"""batch_figure.py: a thousand dispersed runs of Ex. 13.2 on every core, drawn.

The tumbling spacecraft of Example 13.2 (Fig. 13.3) with its inertia J_xx and its
initial rate omega_x dispersed (normal, 5 % and 10 %), run by
attitude.simulate_batch; the figure shows a few runs and the 5-50-95 % envelope of
the body rate omega_x and of the nutation angle theta (3-1-3), and the nominal run
from attitude.run. The README's Python figure (docs/python_batch.png):

    python python/examples/batch_figure.py --out docs/python_batch.png
"""

import argparse
import time

import numpy as np

import attitude


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--out", default="python_batch.png")
    a = ap.parse_args()

    rng = np.random.default_rng(a.seed)
    values = np.column_stack([rng.normal(4000.0, 200.0, a.runs), rng.normal(0.1, 0.01, a.runs)])
    columns = ["omega_x", "theta_313"]
    start = time.perf_counter()
    rows = attitude.simulate_batch("ex13_2", values, ["J_xx", "omega_x"], dt=0.05, outputs=columns)
    elapsed = time.perf_counter() - start
    t = attitude.output_times(40.0, 0.05)
    nominal = attitude.run("ex13_2", output_interval=0.05)
    print(f"{a.runs} runs of 40 s in {elapsed:.2f} s on every core; array {rows.shape}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    for ax, k, label in ((axes[0], 0, "omega_x [deg/s]"), (axes[1], 1, "theta (3-1-3) [deg]")):
        series = np.degrees(rows[:, :, k])
        low, mid, high = np.percentile(series, [5, 50, 95], axis=0)
        for i in range(12):
            ax.plot(t, series[i], color="0.75", linewidth=0.6)
        ax.fill_between(t, low, high, alpha=0.3, label="5-95 %")
        ax.plot(t, mid, label="median")
        ax.plot(t, np.degrees(nominal[columns[k]]), "k--", linewidth=0.8, label="nominal (attitude.run)")
        ax.set_ylabel(label)
    axes[0].set_title(f"Ex. 13.2: {a.runs} runs, J_xx and omega_x(0) dispersed (attitude.simulate_batch)")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(a.out, dpi=80)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
