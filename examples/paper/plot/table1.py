"""Table I as a plot: iterations and episodes to convergence against N."""
import os

from common import COLORS, num, out_dir, plt, read_csv, save, style

PAPER = "paper_iterations"


def log_yerr(mean, ci):
    """Asymmetric error bars that stay above zero on a log axis."""
    return [[min(c, 0.9 * m) for m, c in zip(mean, ci)], ci]


def main():
    d = out_dir()
    rows = read_csv(os.path.join(d, "table1.csv"))
    style()
    fig, (ax_it, ax_ep) = plt.subplots(1, 2, figsize=(10, 4))
    methods = []
    for r in rows:
        if r["method"] not in methods:
            methods.append(r["method"])
    for m in methods:
        mr = [r for r in rows if r["method"] == m]
        n = [num(r["N"]) for r in mr]
        c = COLORS.get(m, None)
        label = mr[0]["label"]
        capped = [int(r["capped"]) + int(r["diverged"]) > 0 for r in mr]
        it = [num(r["mean_iterations"]) for r in mr]
        ax_it.errorbar(n, it, yerr=log_yerr(it, [num(r["ci95_iterations"]) for r in mr]),
                       color=c, marker="o", ms=4, capsize=3, label=label)
        ep = [num(r["mean_episodes"]) for r in mr]
        ax_ep.errorbar(n, ep, yerr=log_yerr(ep, [num(r["ci95_episodes"]) for r in mr]), color=c,
                       marker="o", ms=4, capsize=3, label=label)
        # Cells where some runs did not converge: the mean is a lower bound.
        for x, y, cap in zip(n, it, capped):
            if cap:
                ax_it.plot([x], [y], marker="^", ms=9, mfc="none", color=c)
        pn = [(num(r["N"]), num(r[PAPER]), num(r["paper_ci95"])) for r in mr if r[PAPER]]
        if pn:
            ax_it.errorbar([p[0] for p in pn], [p[1] for p in pn],
                           yerr=log_yerr([p[1] for p in pn], [p[2] for p in pn]),
                           color=c, marker="s", mfc="none", ls=":", capsize=2,
                           label=label + " (paper)")
    ax_it.set_xscale("log")
    ax_it.set_yscale("log")
    ax_it.set_xlabel("N (returns per estimate)")
    ax_it.set_ylabel("iterations to |μ − θ*| < 0.01")
    ax_it.set_title("Iterations (mean ± 95% CI; ▵: some runs capped)")
    ax_ep.set_xscale("log")
    ax_ep.set_yscale("log")
    ax_ep.set_xlabel("N (returns per estimate)")
    ax_ep.set_ylabel("episodes to convergence")
    ax_ep.set_title("Episodes = iterations × returns per step")
    handles, labels = ax_it.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8,
               bbox_to_anchor=(0.5, -0.12))
    fig.suptitle("Table I — scalar LQR, γ = 0.95, σ = 0.01, μ0 = −0.1, runs per cell: %s"
                 % rows[0]["runs"])
    save(fig, os.path.join(d, "table1.png"))


if __name__ == "__main__":
    main()
