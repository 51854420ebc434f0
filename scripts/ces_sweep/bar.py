"""The bar each cell, training and world is judged by (issue 25 for the mail robot, the ces-mcl
table's for localization), and the points a row misses, in words: the summary's "misses" lists
are these. badness/mcl_badness order rows worst first for the "worst cell" of a world or log."""

import math


# Pieces of mail count when requested at least this long before the test run's end: a request
# made later may still be under way when the run stops. The simulator itemises each request for
# at least this long (its request_itemised_s) before folding it into `requests_settled`.
MAIL_MARGIN_S = 120.0

# The bar (issue 25, docs/sweeps.md): every cell and every 2-hour run.
BAR = {
    "mail_delivered_share": 1.0,       # of the pieces that count, all delivered
    "collisions": 0,
    "wrong_location": 0,               # every honk at a requested point (scripts/mail-bar.py)
    "gesture_error_below": 0.01,
    "rmse_below_m": 0.5,
    "delivery_error_below_m": 0.5,     # in at least this share of deliveries:
    "delivery_share_at_least": 0.95,
    "long_collisions": 0,
    "long_position_error_below_m": 1.0,
}
# ces-mcl's bars (scripts/mcl-table.sh, docs/localization.md).
MCL_BAR = {
    "tracking_rmse_at_most_m": 0.15,
    "tracking_max_error_at_most_m": 1.0,
    "converged_at_fraction_at_most": 0.3,
    "lost_fraction_at_most": 0.05,
}


def long_misses(lg):
    """The long run's points: the issue's two (no collision, never 1 m lost) and the project's
    mail bar's "every delivery at the right place"; its delivered / mail is shown, not judged
    (the issue's bar asks all mail delivered of the test runs)."""
    if lg is None:
        return []
    m = []
    if lg["collisions"] > BAR["long_collisions"]:
        m.append(f"long run: {lg['collisions']} collision(s)")
    pe = lg["position_error_max_m"]
    if pe is None or pe >= BAR["long_position_error_below_m"]:
        m.append(f"long run: largest position error {fmt_m(pe)} (bar: < 1 m)")
    if lg["wrong_location"] > 0:
        m.append(f"long run: {lg['wrong_location']} honk(s) at the wrong place")
    return m


def fmt_m(v):
    return "none" if v is None else f"{v:.2f} m"


def fmt_pct(v):
    return "none" if v is None else f"{100 * v:.1f}%"


def cell_misses(r):
    m = []
    if r["delivered"] < r["mail"]:
        m.append(f"mail: {r['delivered']} of {r['mail']} pieces delivered")
    if r["collisions"] > BAR["collisions"]:
        m.append(f"collisions: {r['collisions']}")
    if r["wrong_location"] > BAR["wrong_location"]:
        m.append(f"wrong place: {r['wrong_location']} honk(s)")
    g = r["gesture_error"]
    if g is None or g >= BAR["gesture_error_below"]:
        m.append(f"gesture error {fmt_pct(g)} (bar: < 1%)")
    if r["rmse_m"] is None or r["rmse_m"] >= BAR["rmse_below_m"]:
        m.append(f"position RMSE {fmt_m(r['rmse_m'])} (bar: < 0.5 m)")
    sh = r["delivery_share_under_0_5m"]
    if sh is not None and sh < BAR["delivery_share_at_least"]:
        m.append(f"delivery error < 0.5 m in {fmt_pct(sh)} of {r['deliveries']} deliveries "
                 "(bar: >= 95%)")
    return m


def mcl_misses(r):
    m = []
    b = MCL_BAR
    if r["mode"] == "tracking":
        if r["position_rmse_m"] is None or r["position_rmse_m"] > b["tracking_rmse_at_most_m"]:
            m.append(f"RMSE {fmt_m(r['position_rmse_m'])} (bar: <= 0.15 m)")
        if r["max_error_m"] is None or r["max_error_m"] > b["tracking_max_error_at_most_m"]:
            m.append(f"largest error {fmt_m(r['max_error_m'])} (bar: <= 1 m)")
    else:
        cf = r["converged_at_fraction"]
        if cf is None or cf > b["converged_at_fraction_at_most"]:
            m.append(f"converged at {cf} of the log (bar: <= 0.3)")
        if r["lost_fraction"] is None or r["lost_fraction"] > b["lost_fraction_at_most"]:
            m.append(f"lost {fmt_pct(r['lost_fraction'])} of the steps (bar: <= 5%)")
    if r["mode"] == "kidnapped" and r["recovered_after_s"] is None:
        m.append("did not recover after the kidnapping")
    return m


def badness(r):
    """Sort key, worst first: failed or not run, then more points missed, then the figures."""
    if r["status"] != "ok":
        return (1, 0, 0, 0, 0, 0, 0)
    return (0, len(r["misses"]), r["mail"] - r["delivered"], r["collisions"],
            r["rmse_m"] if r["rmse_m"] is not None else math.inf,
            r["gesture_error"] if r["gesture_error"] is not None else math.inf,
            r["max_delivery_error_m"] or 0.0)


def mcl_badness(r):
    if r["status"] != "ok":
        return (1, 0, 0.0)
    return (0, len(r["misses"]), r["max_error_m"] if r["max_error_m"] is not None else math.inf)


def worst(rows, key):
    """The worst row; of equally bad ones the first in grid order."""
    best = None
    for r in rows:
        if best is None or key(r) > key(best):
            best = r
    return best
