"""What accuracy costs in time: a study that writes docs/accuracy.md and PNGs.

    python benchmarks/accuracy_vs_time.py [--out docs]      (about 3 minutes)

1. statistical error of W_relstd and of the tail exponent against ensemble
   size and wall time, with fitted power laws;
2. finite size: W_relstd, W_sat, lambda against L and H, with the time of each;
3. precision: float32 is not offered (the report says why);
4. the R_c sweep: grid steps against the exact mode;
5. the stick-slip scan: error of alpha_c against run length and fresh
   configurations, and the cost of exact jam detection against plain floats.
"""

import argparse
import math
import os
import platform
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from sam_cli import rng  # noqa: E402
from sam_cli import spec as specs  # noqa: E402
from sam_cli.experiments.silo import run_silo  # noqa: E402
from sam_cli.experiments.stickslip import piston_arguments, run_stickslip  # noqa: E402
from sam_cli.experiments.sweep_rc import run_sweep  # noqa: E402


def spec_of(data):
    return specs.resolve(specs.validate(data, "study"))


def silo(L=20, H=200, n=4000, R_c=0.5, seed=1):
    return spec_of(dict(kind="silo", seed=seed, lattice=dict(L=L, H=H), arching=dict(R_c=R_c),
                        ensemble=dict(n_silos=n), output=dict(path="study.h5")))


def timed(run, spec):
    run(spec)  # warm up: compiles once per variant
    t = time.perf_counter()
    result = run(spec)
    return result, time.perf_counter() - t


def power_law(x, y):
    """Exponent and prefactor of y = a x^b by least squares in logs."""
    b, log_a = np.polyfit(np.log(x), np.log(y), 1)
    return b, math.exp(log_a)


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(rows_i) + " |" for rows_i in rows]
    return "\n".join(lines)


def figure(plt, path, xlabel, ylabel, series, loglog=True):
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for label, x, y, style in series:
        ax.plot(x, y, style, label=label)
    if loglog:
        ax.set_xscale("log")
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(path, bbox_inches="tight", dpi=100)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default="docs")
    out = Path(parser.parse_args().out)
    figs = out / "accuracy"
    figs.mkdir(parents=True, exist_ok=True)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    report = [
        "# What accuracy costs",
        "",
        f"Made by `python benchmarks/accuracy_vs_time.py` on {platform.machine()} with {os.cpu_count()} cores, "
        f"{numba.get_num_threads()} numba threads, numba {numba.__version__} (a shared VM: times vary by "
        "about 20 %).",
    ]

    # 1. statistical error against ensemble size
    sizes = [500, 2000, 8000, 32000]
    rows, errs, tails, walls = [], [], [], []
    for n in sizes:
        result, wall = timed(run_silo, silo(n=n))
        s = result.summary
        errs.append(s["W_relstd_err"])
        tails.append(s["w_bottom_tail_exponent_err"])
        walls.append(wall)
        rows.append([f"{n}", f"{s['W_relstd']:.4f}", f"{s['W_relstd_err']:.2e}",
                     f"{s['w_bottom_tail_exponent']:.2f}", f"{s['w_bottom_tail_exponent_err']:.2e}", f"{wall:.2f}"])
    b_err, _ = power_law(sizes, errs)
    b_tail, _ = power_law(sizes, tails)
    b_time, a_time = power_law(sizes, walls)
    report += ["", "## 1. Statistical error against ensemble size", "",
               "Silos `L = 20, H = 200, R_c = 0.5`, uniform law, all observables on.", "",
               table(["silos", "W_relstd", "its error", "tail exponent", "its error", "wall s"], rows), "",
               f"Fitted laws: error of W_relstd ~ N^{b_err:.3f}, error of the tail exponent ~ N^{b_tail:.3f} "
               f"(both expected -1/2), wall time ~ N^{b_time:.2f}. So each halving of the error costs four "
               f"times the silos and the time: at {walls[-1] / sizes[-1] * 1e6:.1f} us per silo, an error of "
               f"1e-4 on W_relstd needs {sizes[-1] * (errs[-1] / 1e-4) ** 2:.3g} silos, "
               f"{walls[-1] * (errs[-1] / 1e-4) ** 2:.0f} s.", "", "![error against size](accuracy/error_vs_size.png)"]
    figure(plt, figs / "error_vs_size.png", "silos N", "standard error",
           [("W_relstd", sizes, errs, "o-"), ("tail exponent", sizes, tails, "s-"),
            (r"$N^{-1/2}$ guide", sizes, errs[0] * np.sqrt(sizes[0] / np.array(sizes)), "k--")])

    # 2. finite size
    rows = []
    lam_L = []
    for L, H in [(10, 200), (20, 200), (40, 400), (20, 100), (20, 400)]:
        result, wall = timed(run_silo, silo(L=L, H=H, n=4000))
        s = result.summary
        if (L, H) in ((10, 200), (20, 200), (40, 400)):
            lam_L.append((L, s["lambda"]))
        rows.append([f"{L}", f"{H}", f"{s['W_relstd']:.4f} ± {s['W_relstd_err']:.4f}",
                     f"{s['W_sat']:.1f} ± {s['W_sat_err']:.1f}", f"{s['lambda']:.2f} ± {s['lambda_err']:.2f}", f"{wall:.2f}"])
    report += ["", "## 2. Finite size", "", "4000 silos, `R_c = 0.5`, uniform law.", "",
               table(["L", "H", "W_relstd", "W_sat", "lambda", "wall s"], rows), "",
               "lambda grows about linearly with L (Janssen-like screening, docs/model.md section 7) and does not depend on H "
               "once H is several lambda; the time grows like L H."]
    Ls, lams = zip(*sorted(set(lam_L)))
    figure(plt, figs / "lambda_vs_L.png", "L", r"$\lambda$ (rows)", [("R_c = 0.5", Ls, lams, "o-")])
    report += ["", "![lambda against L](accuracy/lambda_vs_L.png)"]

    # 3. precision
    report += ["", "## 3. Precision", "",
               "Only float64 is offered. A float32 kernel would not meet the mass balance the spec demands "
               "(1e-12 relative in silos of H = 1e5: float32 rounds at 6e-8), would break the bit-for-bit "
               "agreement between the kernel, the reference and the R_c sweep, and the kernel's cost is in "
               "the 64-bit counter-based hash, which float32 does not make cheaper."]

    # 4. R_c sweep
    rows = []
    sweep_base = dict(kind="sweep-rc", seed=12345, lattice=dict(L=20, H=200), ensemble=dict(n_silos=16),
                      output=dict(path="study.h5"))
    exact, t_exact = timed(run_sweep, spec_of(dict(sweep_base, sweep=dict(R_c_min=0.3, R_c_max=0.6))))
    base = exact.summary["n_rearrangements"]
    for dR in (1e-2, 1e-3, 1e-4, 1e-5):
        result, t = timed(run_sweep, spec_of(dict(sweep_base, sweep=dict(R_c_min=0.3, R_c_max=0.6, mode="grid", dR=dR))))
        s = result.summary
        rows.append([f"grid {dR:g}", f"{t:.3f}", f"{s['n_rearrangements'] / base:.3f}",
                     f"{s['delta_exponent']:.3f} ± {s['delta_exponent_err']:.3f}"])
    s = exact.summary
    rows.append(["exact", f"{t_exact:.3f}", "1", f"{s['delta_exponent']:.3f} ± {s['delta_exponent_err']:.3f}"])
    report += ["", "## 4. The R_c sweep", "", "16 silos `L = 20, H = 200`, `R_c` in [0.3, 0.6].", "",
               table(["mode", "wall s", "rearrangements found", "exponent of P(Delta)"], rows)]

    # 5. stick-slip scan
    def scan(steps, n_fresh, n_runs=8):
        data = dict(kind="stickslip", seed=7, lattice=dict(L=20, b=0.75), arching=dict(R_c=0.5),
                    piston=dict(steps=steps, n_runs=n_runs, n_fresh=n_fresh),
                    scan=dict(p=[0.05], alpha_min=0.7, alpha_max=1.0, n_alpha=7), output=dict(path="study.h5"))
        result, t = timed(run_stickslip, spec_of(data))
        d = {k: v.data for k, v in result.datasets.items()}
        return d["scan/alpha_c"][0], d["scan/alpha_c_err"][0], d["scan/alpha_c_dynamics"][0], d["scan/alpha_c_dynamics_err"][0], t

    rows, steps_list, dyn_errs, fresh_list, fresh_errs = [], [2500, 10000, 40000], [], [2500, 10000, 40000], []
    for steps in steps_list:
        a, ea, d, ed, t = scan(steps, 10000)
        dyn_errs.append(ed)
        rows.append([f"{steps}", "10000", f"{a:.4f} ± {ea:.4f}", f"{d:.4f} ± {ed:.4f}", f"{t:.1f}"])
    for n_fresh in fresh_list:
        a, ea, d, ed, t = scan(10000, n_fresh)
        fresh_errs.append(ea)
        rows.append(["10000", f"{n_fresh}", f"{a:.4f} ± {ea:.4f}", f"{d:.4f} ± {ed:.4f}", f"{t:.1f}"])
    b_dyn, _ = power_law(steps_list, dyn_errs)
    b_fresh, _ = power_law(fresh_list, fresh_errs)
    report += ["", "## 5. The stick-slip scan", "",
               "Cell `L = 20, b = 0.75, R_c = 0.5`, `p = 0.05`, 7 alphas in [0.7, 1], 8 runs.", "",
               table(["steps per run", "fresh configurations", "alpha_c from pi", "alpha_c from the drift", "wall s"], rows), "",
               f"The dynamical error falls like steps^{b_dyn:.2f}, the error from pi like n_fresh^{b_fresh:.2f} "
               "(both expected -1/2).", "", "![alpha_c error](accuracy/alpha_c_error.png)"]
    figure(plt, figs / "alpha_c_error.png", "steps per run / fresh configurations", r"error of $\alpha_c$",
           [("from the drift, against steps", steps_list, dyn_errs, "o-"),
            ("from pi, against n_fresh", fresh_list, fresh_errs, "s-")])

    from sam_cli.kernels.piston import fresh_configurations, fresh_configurations_plain

    rows = []
    for L, H, R_c in ((20, 30, 0.5), (2, 6000, None)):
        data = dict(kind="stickslip", seed=1, lattice=dict(L=L, H=H), piston=dict(alpha=0.9), output=dict(path="s.h5"))
        if R_c is not None:
            data["arching"] = dict(R_c=R_c)
        args = piston_arguments(spec_of(data))
        n = 20000 if H < 100 else 200
        keys = rng.silo_keys(1, 0, n)
        log_fs, log_fw, plain = np.zeros((1, n)), np.zeros((1, n)), np.zeros(n)
        k = (args["L"], args["H"], args["law"])
        exact = fresh_configurations(args["arching"])
        plain_kernel = fresh_configurations_plain(args["arching"])
        times = {}
        for _ in range(2):
            t = time.perf_counter()
            exact(keys, *k, args["R_c"], args["slip_gap"], args["one_sided"], np.array([0.9]), log_fs, log_fw)
            times["exact"] = time.perf_counter() - t
            t = time.perf_counter()
            plain_kernel(keys, *k, R_c or 0.0, 0.9, plain)
            times["plain"] = time.perf_counter() - t
        wrong = np.mean(np.isneginf(log_fs[0]) != (plain == 0.0))
        rows.append([f"{L} x {H}" + (" R_c = 0.5" if R_c else ", no arching"), f"{n / times['exact']:.3g}",
                     f"{n / times['plain']:.3g}", f"{times['exact'] / times['plain']:.2f}", f"{wrong:.0%}"])
    report += ["", "Exact jam detection (linear loads rescaled by powers of two, log loads if a share underflows) against plain float64 (`F_s == 0.0`), fresh configurations at "
               "alpha = 0.9:", "",
               table(["cell (L x H)", "exact configs/s", "plain configs/s", "cost of exactness", "plain floats wrong"], rows)]
    (out / "accuracy.md").write_text("\n".join(report) + "\n")
    print("\n".join(report))


if __name__ == "__main__":
    main()
