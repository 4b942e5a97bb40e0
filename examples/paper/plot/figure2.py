"""Figure 2: mu against iterations on three LQR domains, one panel each."""
import math
import os

from common import COLORS, num, out_dir, plt, read_csv, save, style

STYLE = {"pgpe_paper": ":", "pgpe_tuned": "-", "natural_0.5": "-", "npgpe_bh": "-",
         "npgpe_0": "--"}
YLIM = (-1.3, 0.3)


def main():
    d = out_dir()
    rows = read_csv(os.path.join(d, "figure2.csv"))
    style()
    domains, methods = [], []
    for r in rows:
        if r["domain"] not in domains:
            domains.append(r["domain"])
        if r["method"] not in methods:
            methods.append(r["method"])
    fig, axes = plt.subplots(1, len(domains), figsize=(13, 4), sharey=True)
    for ax, dom in zip(axes, domains):
        dr = [r for r in rows if r["domain"] == dom]
        theta_star = num(dr[0]["theta_star"])
        notes = []
        for m in methods:
            mr = [r for r in dr if r["method"] == m]
            it = [num(r["iteration"]) for r in mr]
            mu = [num(r["mu_run0"]) for r in mr]
            c = COLORS.get(m)
            ax.fill_between(it, [num(r["q10"]) for r in mr], [num(r["q90"]) for r in mr],
                            color=c, alpha=0.15, lw=0)
            ax.plot(it, mu, color=c, ls=STYLE.get(m, "-"), lw=1.4, label=mr[0]["label"])
            # Mark where the plotted run diverged (its last finite mean, clipped to the axes).
            for i, y in enumerate(mu):
                if not math.isfinite(y):
                    if i > 0:
                        last = min(max(mu[i - 1], YLIM[0]), YLIM[1])
                        ax.plot([it[i - 1]], [last], marker="x", color=c, ms=8, mew=2,
                                clip_on=False)
                    break
            div = num(mr[-1]["diverged_share"])
            if div > 0:
                notes.append(("%s: %.0f%% of runs diverged" % (mr[0]["label"], 100 * div), c))
        for k, (text, c) in enumerate(notes):
            ax.text(0.98, 0.04 + 0.07 * k, text, transform=ax.transAxes, ha="right",
                    fontsize=8, color="k", bbox=dict(fc="white", ec=c, lw=1.0, alpha=0.9))
        ax.axhline(theta_star, color="k", ls="--", lw=0.8)
        ax.set_title("%s, θ* = %.4f" % (dr[0]["domain_text"], theta_star))
        ax.set_xlabel("iteration")
        ax.set_ylim(*YLIM)
    axes[0].set_ylabel("μ (run 0; band: 10–90% of runs)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), bbox_to_anchor=(0.5, -0.08))
    fig.suptitle("Figure 2 — same step sizes on every domain (2000 returns per step)")
    save(fig, os.path.join(d, "figure2.png"))


if __name__ == "__main__":
    main()
