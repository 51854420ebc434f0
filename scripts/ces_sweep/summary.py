"""The summary's readable forms: summary.md (the worst cell per world or log, the pooled
figures, every training and cell) and summary.png (per world or log, each cell's figures against
the bar, points placed by rank so that the figure is the same every time). Both are made from
the gathered summary (and the program's name) alone."""

import os

from .bar import BAR, MAIL_MARGIN_S, MCL_BAR, badness, mcl_badness, worst
from .common import fmt_num, say, write_atomically
from .plan import GESTURE_SEED_OFFSET


def md_num(v, f="{:.2f}"):
    return "—" if v is None else f.format(v)


def write_markdown(s, summary, path):
    L = []
    sw = summary["sweep"]
    c = summary["counts"]
    if s["program"] == "mail":
        L.append(f"# ces-sweep: mail, {len(sw['worlds'])} world(s) × {len(sw['train_seeds'])} "
                 f"training seed(s) × {len(sw['test_seeds'])} test seed(s)\n")
        L.append(f"Test runs {fmt_num(sw['test_time'])} s, gesture sessions "
                 f"{fmt_num(sw['gesture_time'])} s (seed test + {GESTURE_SEED_OFFSET}), training "
                 f"{fmt_num(sw['train_time'])} s, one "
                 + (f"{fmt_num(sw['long_time'])} s run per training (seed: the first test seed)"
                    if sw["long_time"] > 0 else "no long run")
                 + f". Mail counts the pieces requested at least {MAIL_MARGIN_S:.0f} s before a run's end.\n")
        L.append(f"Cells: {c['cells']}, ok {c['ok']}, failed {c['failed']}, not run "
                 f"{c['not_run']}. **Bar {'met' if summary['bar_met'] else 'NOT met'}** "
                 "(all mail delivered, 0 collisions, 0 at the wrong place, gesture error < 1%, "
                 "position RMSE < 0.5 m, delivery error < 0.5 m in >= 95% of deliveries per cell "
                 "and pooled per world; every long run (the 2-hour run) 0 collisions and position error < 1 m).\n")
        head = ("| world | train | test | status | mail delivered | collisions | wrong | RMSE m | "
                "max delivery error m | < 0.5 m | gesture error | misses |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|")

        def row(r):
            if r["status"] != "ok":
                return (f"| {r['world']} | {r['train_seed']} | {r['test_seed']} | **{r['status']}** "
                        f"| | | | | | | | {r['error']} (`{r['log']}`) |")
            return (f"| {r['world']} | {r['train_seed']} | {r['test_seed']} | ok | "
                    f"{r['delivered']} / {r['mail']} | {r['collisions']} | {r['wrong_location']} | "
                    f"{md_num(r['rmse_m'])} | {md_num(r['max_delivery_error_m'])} | "
                    f"{md_num(r['delivery_share_under_0_5m'], '{:.0%}')} | "
                    f"{md_num(r['gesture_error'], '{:.1%}')} | {'; '.join(r['misses']) or '—'} |")
        L.append("## Worst cell per world\n")
        L.append(head)
        for w in summary["worlds"]:
            mine = [r for r in summary["cells"] if r["world"] == w["world"]]
            if mine:
                L.append(row(worst(mine, badness)))
        L.append("\n## Per world, pooled\n")
        L.append("| world | cells ok | mail delivered | collisions | deliveries < 0.5 m (pooled) | "
                 "worst RMSE m | worst gesture error | long run: collisions, worst position error | "
                 "misses |\n|---|---|---|---|---|---|---|---|---|")
        for w in summary["worlds"]:
            L.append(f"| {w['world']} | {w['ok']} / {w['cells']} | {w['delivered']} / {w['mail']} | "
                     f"{w['collisions']} | {md_num(w['delivery_share_under_0_5m'], '{:.1%}')} of "
                     f"{w['deliveries']} | {md_num(w['rmse_m_max'])} | "
                     f"{md_num(w['gesture_error_max'], '{:.1%}')} | {w['long_collisions']}, "
                     f"{md_num(w['long_position_error_max_m'])} m | "
                     f"{'; '.join(w['misses']) or '—'} |")
        L.append("\n## Trainings and their long runs\n")
        L.append("| world | train | status | long seed | delivered / mail | wrong | collisions | "
                 "largest position error m | misses |\n|---|---|---|---|---|---|---|---|---|")
        for t in summary["trainings"]:
            lg = t["long"]
            if t["status"] != "ok":
                L.append(f"| {t['world']} | {t['train_seed']} | **{t['status']}** | | | | | | "
                         f"{t['error']} (`{t['log']}`) |")
            elif lg is None:
                L.append(f"| {t['world']} | {t['train_seed']} | ok | (no long run) | | | | | — |")
            else:
                L.append(f"| {t['world']} | {t['train_seed']} | ok | {t['long_seed']} | "
                         f"{lg['delivered']} / {lg['mail']} | {lg['wrong_location']} | "
                         f"{lg['collisions']} | {md_num(lg['position_error_max_m'])} | "
                         f"{'; '.join(t['misses']) or '—'} |")
        L.append("\n## All cells\n")
        L.append(head)
        for r in summary["cells"]:
            L.append(row(r))
    else:
        L.append(f"# ces-sweep: ces-mcl, {len(sw['logs'])} log(s) × {len(sw['modes'])} mode(s) × "
                 f"{len(sw['seeds'])} seed(s)\n")
        L.append(f"Cells: {c['cells']}, ok {c['ok']}, failed {c['failed']}, not run "
                 f"{c['not_run']}. **Bars {'met' if summary['bar_met'] else 'NOT met'}** "
                 "(docs/localization.md: tracking RMSE <= 0.15 m and never 1 m off; global and "
                 "kidnapped converged within 30% of the log, lost <= 5%; kidnapped recovered).\n")
        head = ("| log | mode | seed | status | RMSE m | max error m | lost | converged at | "
                "recovered after s | misses |\n|---|---|---|---|---|---|---|---|---|---|")

        def row(r):
            if r["status"] != "ok":
                return (f"| {r['log_file']} | {r['mode']} | {r['seed']} | **{r['status']}** | | | | "
                        f"| | {r['error']} (`{r['log']}`) |")
            return (f"| {r['log_file']} | {r['mode']} | {r['seed']} | ok | "
                    f"{md_num(r['position_rmse_m'], '{:.3f}')} | {md_num(r['max_error_m'])} | "
                    f"{md_num(r['lost_fraction'], '{:.1%}')} | "
                    f"{md_num(r['converged_at_fraction'])} | {md_num(r['recovered_after_s'], '{:.1f}')} | "
                    f"{'; '.join(r['misses']) or '—'} |")
        L.append("## Worst cell per log\n")
        L.append(head)
        for lg in summary["logs"]:
            mine = [r for r in summary["cells"] if r["log_file"] == lg["log_file"]]
            if mine:
                L.append(row(worst(mine, mcl_badness)))
        L.append("\n## All cells\n")
        L.append(head)
        for r in summary["cells"]:
            L.append(row(r))
    write_atomically(path, "\n".join(L) + "\n")


def write_png(s, summary, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        say("matplotlib is not installed: no summary.png (apt-get install python3-matplotlib)")
        return
    ok = [r for r in summary["cells"] if r["status"] == "ok"]
    if s["program"] == "mail":
        groups = [w["world"] for w in summary["worlds"]]
        key = "world"
        panels = [("delivery error (m), every delivery", lambda rs: [e for r in rs
                                                                      for e in r["delivery_errors_m"]],
                   BAR["delivery_error_below_m"]),
                  ("position RMSE (m), per cell", lambda rs: [r["rmse_m"] for r in rs
                                                              if r["rmse_m"] is not None],
                   BAR["rmse_below_m"]),
                  ("collisions, per cell (bar: 0)", lambda rs: [r["collisions"] for r in rs], 0),
                  ("gesture error (%), per cell", lambda rs: [100 * r["gesture_error"] for r in rs
                                                              if r["gesture_error"] is not None],
                   100 * BAR["gesture_error_below"])]
    else:
        groups = [lg["log_file"] for lg in summary["logs"]]
        key = "log_file"
        panels = [("position RMSE (m), per cell", lambda rs: [r["position_rmse_m"] for r in rs
                                                              if r["position_rmse_m"] is not None],
                   MCL_BAR["tracking_rmse_at_most_m"]),
                  ("largest error (m), per cell", lambda rs: [r["max_error_m"] for r in rs
                                                              if r["max_error_m"] is not None],
                   MCL_BAR["tracking_max_error_at_most_m"]),
                  ("lost share (%), per cell", lambda rs: [100 * r["lost_fraction"] for r in rs
                                                           if r["lost_fraction"] is not None],
                   100 * MCL_BAR["lost_fraction_at_most"])]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.8), squeeze=False)
    for ax, (title, get, line) in zip(axes[0], panels):
        data = [get([r for r in ok if r[key] == g]) for g in groups]
        pos = list(range(1, len(groups) + 1))
        nonempty = [(p, d) for p, d in zip(pos, data) if d]
        if nonempty:
            ax.boxplot([d for _, d in nonempty], positions=[p for p, _ in nonempty], widths=0.5,
                       showfliers=False)
            for p, d in nonempty:
                # Points spread across the box by their rank, so that the plot is the same every
                # time (no random jitter).
                n = len(d)
                xs = [p - 0.18 + 0.36 * (i + 0.5) / n for i in range(n)]
                ax.plot(xs, d, ".", color="black", alpha=0.5, markersize=4)
        ax.axhline(line, color="red", linestyle="--", linewidth=1, label="the bar")
        if title.startswith("collisions"):  # counts: from 0, whole numbers
            top = max([max(d) for d in data if d], default=0)
            ax.set_ylim(-0.5, max(1, top) + 0.5)
            ax.yaxis.get_major_locator().set_params(integer=True)
        ax.set_xticks(pos)
        ax.set_xticklabels(groups, rotation=20)
        ax.set_title(title, fontsize=10)
    axes[0][0].legend(loc="upper right", fontsize=8)
    fig.suptitle(f"ces-sweep {s['program']}: {summary['counts']['ok']} of "
                 f"{summary['counts']['cells']} cells ok, bar {'met' if summary['bar_met'] else 'NOT met'}")
    fig.tight_layout()
    tmp = f"{path}.tmp{os.getpid()}.png"
    fig.savefig(tmp, dpi=100)
    plt.close(fig)
    os.replace(tmp, path)
