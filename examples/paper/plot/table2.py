"""Table II plots: learning curves, and the flights of rho0 and of the best gains."""
import math
import os

from common import COLORS, num, out_dir, plt, read_csv, save, style

TITLE = {"d1": "d₁ = ‖·‖₁", "d2": "d₂ = ‖·‖₂²"}

# Student-t 0.975 quantiles by degrees of freedom (1-30), then the normal's.
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
        2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
        2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042]


def t975(dof):
    return T975[dof - 1] if dof <= len(T975) else 1.96


def learning_curves(d, rows):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, dist in zip(axes, ["d1", "d2"]):
        dr = [r for r in rows if r["distance"] == dist]
        methods = []
        for r in dr:
            if r["method"] not in methods:
                methods.append(r["method"])
        j0 = None
        for m in methods:
            mr = [r for r in dr if r["method"] == m]
            j0 = num(mr[0]["return_of_mean"])
            alpha = num(mr[0]["alpha"])
            label = mr[0]["label"] + ("" if alpha == 0 else " α=%g" % alpha)
            repeats = sorted({int(r.get("repeat", 0) or 0) for r in mr})
            curves = [[num(r["return_of_mean"]) for r in mr if int(r.get("repeat", 0) or 0) == k]
                      for k in repeats]
            its = [num(r["iteration"]) for r in mr if int(r.get("repeat", 0) or 0) == repeats[0]]
            if len(curves) == 1:
                ax.plot(its, curves[0], color=COLORS.get(m), marker=".", ms=3, lw=1.4, label=label)
                continue
            # Mean over the seeds and its 95 % Student-t interval, at each iteration
            # every seed reached (a run stopped early ends its curve).
            n_it = min(len(c) for c in curves)
            mean, half = [], []
            for i in range(n_it):
                vals = [c[i] for c in curves]
                mu = sum(vals) / len(vals)
                sd = math.sqrt(sum((v - mu) ** 2 for v in vals) / (len(vals) - 1))
                mean.append(mu)
                half.append(t975(len(vals) - 1) * sd / math.sqrt(len(vals)))
            ax.plot(its[:n_it], mean, color=COLORS.get(m), lw=1.4,
                    label="%s (mean of %d seeds)" % (label, len(curves)))
            ax.fill_between(its[:n_it], [a - h for a, h in zip(mean, half)],
                            [a + h for a, h in zip(mean, half)], color=COLORS.get(m), alpha=0.2,
                            lw=0)
        if j0 is not None:
            ax.axhline(j0, color="k", ls="--", lw=0.8, label="R(ρ0)")
        ax.set_title("%s: return of the mean, 95 %% band over seeds" % TITLE[dist]
                     if any(int(r.get("repeat", 0) or 0) > 0 for r in dr)
                     else "return of the mean, %s" % TITLE[dist])
        # A crashed flight scores far below the rest: keep the axis on the flights that fly.
        vals = sorted(num(r["return_of_mean"]) for r in dr)
        if vals and j0 is not None and vals[0] < 3 * j0:
            ax.set_ylim(bottom=1.5 * j0, top=0.02 * abs(j0) + max(vals))
            ax.text(0.02, 0.02, "runs below the axis crashed (return %.3g)" % vals[0],
                    transform=ax.transAxes, fontsize=7)
        ax.set_xlabel("iteration")
        ax.set_ylabel("return")
        ax.legend()
    save(fig, os.path.join(d, "table2.png"))


def flights(d):
    data = {}
    for dist in ["d1", "d2"]:
        path = os.path.join(d, "table2_flight_%s.csv" % dist)
        if os.path.exists(path):
            data[dist] = read_csv(path)
    if not data:
        return
    fig = plt.figure(figsize=(12, 5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    first = data.get("d1") or next(iter(data.values()))
    ref = [r for r in first if r["gains"] == "rho0"]
    ax3.plot([num(r["x_ref"]) for r in ref], [num(r["y_ref"]) for r in ref],
             [num(r["z_ref"]) for r in ref], "k--", lw=0.8, label="reference ξ̃")
    for g, c in [("rho0", "#7f7f7f"), ("best", "#d62728")]:
        rr = [r for r in first if r["gains"] == g]
        ax3.plot([num(r["x"]) for r in rr], [num(r["y"]) for r in rr], [num(r["z"]) for r in rr],
                 color=c, lw=1.0, label="ρ0" if g == "rho0" else rr[0]["label"])
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    ax3.set_title("flight (d₁ gains)")
    ax3.legend(loc="upper left", fontsize=7)
    for k, dist in enumerate(["d1", "d2"]):
        if dist not in data:
            continue
        ax = fig.add_subplot(2, 2, 2 + 2 * k)
        for g, c in [("rho0", "#7f7f7f"), ("best", "#d62728")]:
            rr = [r for r in data[dist] if r["gains"] == g and r["reward"] != ""]
            ax.plot([num(r["t"]) for r in rr], [num(r["reward"]) for r in rr], color=c, lw=0.8,
                    label="ρ0" if g == "rho0" else rr[0]["label"])
        ax.set_ylabel("reward, %s" % TITLE[dist])
        ax.legend(fontsize=7)
        if k == 1:
            ax.set_xlabel("t [s]")
    fig.suptitle("Per-step reward along the flight (as the paper's Figure 4)")
    save(fig, os.path.join(d, "table2_flight.png"))


def main():
    d = out_dir()
    style()
    learning_curves(d, read_csv(os.path.join(d, "table2.csv")))
    flights(d)


if __name__ == "__main__":
    main()
