#!/usr/bin/python3
"""The wall-following comparison's data side (scripts/wall-following.sh, docs/learning.md
"Real sonar"): the splits, scikit-learn's models on them, and the scores.

  wall-following.py split CSV DIR [--test-from start|end] [--test-fraction F] [--folds K]
                                  [--seed S] [--rows N]
      DIR/chronological/{train,test}.csv and DIR/random10/fold-K/{train,test}.csv
  wall-following.py peers DIR --hidden H [--seed S]
      every split's sklearn_logreg.json, sklearn_mlp.json, sklearn_forest.json
  wall-following.py report DIR OUT
      OUT/report.json and OUT/confusion.png from every split's predictions
  wall-following.py check PREDICTIONS.json --min-accuracy A [--same-as OTHER.json]
      exit 1 unless the predictions' accuracy is at least A and (with --same-as) their
      probabilities are bit for bit another run's (the suite's slice test)

Predictions files have the format ces::datasets::save_predictions writes: classes, labels,
probabilities (one row per test reading), train_s, predict_us.
"""
import argparse
import gzip
import json
import os
import sys
import time

CLASSES = ["Move-Forward", "Sharp-Right-Turn", "Slight-Right-Turn", "Slight-Left-Turn"]
MODELS = ["ces", "sklearn_mlp", "sklearn_logreg", "sklearn_forest"]


def read_rows(path):
    opener = gzip.open if open(path, "rb").read(2) == b"\x1f\x8b" else open
    with opener(path, "rt") as f:
        return [line.rstrip("\r\n") for line in f if line.strip()]


def write_rows(path, rows):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("".join(r + "\n" for r in rows))
    os.replace(tmp, path)


def splits(d):
    """Every split directory under d, chronological first, folds in order."""
    out = []
    if os.path.isdir(os.path.join(d, "chronological")):
        out.append(("chronological", os.path.join(d, "chronological")))
    r = os.path.join(d, "random10")
    if os.path.isdir(r):
        for f in sorted(os.listdir(r)):
            out.append(("random10", os.path.join(r, f)))
    return out


def cmd_split(a):
    rows = read_rows(a.csv)
    if a.rows:
        rows = rows[: a.rows]
    n = len(rows)
    k = int(round(n * a.test_fraction))
    if not 0 < k < n:
        sys.exit(f"wall-following: --test-fraction {a.test_fraction} leaves no test or no training rows")
    if a.test_from == "end":
        train, test = rows[: n - k], rows[n - k:]
    else:
        train, test = rows[k:], rows[:k]
    write_rows(os.path.join(a.dir, "chronological", "train.csv"), train)
    write_rows(os.path.join(a.dir, "chronological", "test.csv"), test)
    if a.folds > 1:
        import numpy as np
        from sklearn.model_selection import StratifiedKFold
        labels = np.array([r.rsplit(",", 1)[1] for r in rows])
        folds = StratifiedKFold(n_splits=a.folds, shuffle=True, random_state=a.seed)
        for i, (tr, te) in enumerate(folds.split(np.zeros(n), labels)):
            d = os.path.join(a.dir, "random10", f"fold-{i:02d}")
            write_rows(os.path.join(d, "train.csv"), [rows[j] for j in tr])
            write_rows(os.path.join(d, "test.csv"), [rows[j] for j in te])


def load_xy(path):
    import numpy as np
    rows = [r.split(",") for r in read_rows(path)]
    x = np.array([[float(v) for v in r[:24]] for r in rows])
    y = np.array([CLASSES.index(r[24].strip()) for r in rows])
    return x, y


def save_predictions(path, y, proba, train_s, predict_us):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump({"classes": CLASSES, "labels": [int(v) for v in y],
                   "probabilities": [[float(p) for p in row] for row in proba],
                   "train_s": train_s, "predict_us": predict_us}, f)
    os.replace(tmp, path)


def cmd_peers(a):
    import warnings
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.linear_model import LogisticRegression
    from sklearn.neural_network import MLPClassifier
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    warnings.filterwarnings("ignore", category=ConvergenceWarning)
    # What a practitioner tries first: standardised inputs, scikit-learn's defaults otherwise,
    # the MLP with as many hidden units as the CES net, the forest on both cores.
    models = {
        "sklearn_logreg": lambda: make_pipeline(StandardScaler(), LogisticRegression(max_iter=1000)),
        "sklearn_mlp": lambda: make_pipeline(
            StandardScaler(), MLPClassifier(hidden_layer_sizes=(a.hidden,), random_state=a.seed)),
        "sklearn_forest": lambda: make_pipeline(
            StandardScaler(), RandomForestClassifier(n_estimators=200, random_state=a.seed, n_jobs=2)),
    }
    for kind, d in splits(a.dir):
        xtr, ytr = load_xy(os.path.join(d, "train.csv"))
        xte, yte = load_xy(os.path.join(d, "test.csv"))
        for name, make in models.items():
            m = make()
            t0 = time.perf_counter()
            m.fit(xtr, ytr)
            train_s = time.perf_counter() - t0
            t0 = time.perf_counter()
            proba = m.predict_proba(xte)
            predict_us = (time.perf_counter() - t0) * 1e6 / len(yte)
            save_predictions(os.path.join(d, name + ".json"), yte, proba, train_s, predict_us)
            print(f"  {d}: {name} trained in {train_s:.2f} s", flush=True)


def scores(preds):
    """accuracy, macro_f1, ece, train_s, predict_us over the pooled test rows of one or more
    predictions files (a k-fold split: every row once); the times are means over the files."""
    import numpy as np
    y = np.concatenate([np.array(p["labels"]) for p in preds])
    proba = np.concatenate([np.array(p["probabilities"]) for p in preds])
    guess = proba.argmax(axis=1)
    right = guess == y
    f1 = []
    for c in range(len(CLASSES)):
        tp = np.sum((guess == c) & (y == c))
        fp = np.sum((guess == c) & (y != c))
        fn = np.sum((guess != c) & (y == c))
        f1.append(0.0 if tp == 0 else 2 * tp / (2 * tp + fp + fn))
    # Expected calibration error of the chosen class's probability, 10 equal-width bins.
    conf = proba.max(axis=1)
    bins = np.minimum((conf * 10).astype(int), 9)
    ece = sum(abs(right[bins == b].mean() - conf[bins == b].mean()) * np.sum(bins == b)
              for b in range(10) if np.any(bins == b)) / len(y)
    confusion = np.zeros((len(CLASSES), len(CLASSES)), dtype=int)
    for t, g in zip(y, guess):
        confusion[t, g] += 1
    # What the probabilities buy: how often the model is wrong where it is sure (the chosen
    # class at 0.9 or more) and where it is not, and how sure it was on the readings it got wrong.
    sure = conf >= 0.9
    unsure_share = float(np.mean(~sure))
    spread = {"unsure_share": round(unsure_share, 4),
              "error_when_sure": round(float(np.mean(~right[sure])), 4) if sure.any() else None,
              "error_when_unsure": round(float(np.mean(~right[~sure])), 4) if (~sure).any() else None,
              "errors_flagged_unsure": round(float(np.mean(~sure[~right])), 4) if (~right).any() else None,
              "wrong_median_p": round(float(np.median(conf[~right])), 4) if (~right).any() else None}
    return {"accuracy": round(float(right.mean()), 4), "macro_f1": round(float(np.mean(f1)), 4),
            "train_s": round(float(np.mean([p["train_s"] for p in preds])), 3),
            "predict_us": round(float(np.mean([p["predict_us"] for p in preds])), 2),
            "ece": round(float(ece), 4), "rows": int(len(y)), "spread": spread}, confusion


def cmd_report(a):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    report, confusions = {}, {}
    for kind in ["chronological", "random10"]:
        dirs = [d for k, d in splits(a.dir) if k == kind]
        if not dirs:
            continue
        report[kind] = {}
        for m in MODELS:
            preds = [json.load(open(os.path.join(d, m + ".json"))) for d in dirs]
            report[kind][m], confusions[(kind, m)] = scores(preds)
    os.makedirs(a.out, exist_ok=True)
    tmp = os.path.join(a.out, ".report.json.tmp")
    with open(tmp, "w") as f:
        json.dump(report, f, indent=2)
        f.write("\n")
    os.replace(tmp, os.path.join(a.out, "report.json"))
    # CES and the best peer (by accuracy on the chronological split), on each split.
    kinds = list(report)
    peers = [m for m in MODELS if m != "ces"]
    best = max(peers, key=lambda m: report[kinds[0]][m]["accuracy"])
    fig, axes = plt.subplots(len(kinds), 2, figsize=(10, 4.6 * len(kinds)), squeeze=False)
    short = ["forward", "sharp right", "slight right", "slight left"]
    for i, kind in enumerate(kinds):
        for j, m in enumerate(["ces", best]):
            c = confusions[(kind, m)]
            ax = axes[i][j]
            ax.imshow(c / c.sum(axis=1, keepdims=True), cmap="Blues", vmin=0, vmax=1)
            for t in range(4):
                for g in range(4):
                    ax.text(g, t, str(c[t, g]), ha="center", va="center",
                            color="white" if c[t, g] > 0.5 * c[t].sum() else "black")
            ax.set_xticks(range(4), short, rotation=20)
            ax.set_yticks(range(4), short)
            ax.set_xlabel("predicted")
            ax.set_ylabel("given command")
            ax.set_title(f"{m}, {kind}: accuracy {report[kind][m]['accuracy']:.3f}")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, ".confusion.tmp.png"))
    os.replace(os.path.join(a.out, ".confusion.tmp.png"), os.path.join(a.out, "confusion.png"))
    for kind in kinds:
        for m in MODELS:
            s = report[kind][m]
            u = s["spread"]
            print(f"{kind:14s} {m:15s} accuracy {s['accuracy']:.4f}  macro-F1 {s['macro_f1']:.4f}  "
                  f"ECE {s['ece']:.4f}  train {s['train_s']:.2f} s  predict {s['predict_us']:.1f} us  "
                  f"unsure {u['unsure_share']:.3f}: errors {u['error_when_sure']} sure / "
                  f"{u['error_when_unsure']} unsure, {u['errors_flagged_unsure']} of errors unsure")


def cmd_check(a):
    p = json.load(open(a.predictions))
    s, _ = scores([p])
    print(f"accuracy {s['accuracy']:.4f} on {s['rows']} readings (required: {a.min_accuracy})")
    ok = s["accuracy"] >= a.min_accuracy
    if a.same_as:
        q = json.load(open(a.same_as))
        same = p["labels"] == q["labels"] and p["probabilities"] == q["probabilities"]
        print(f"probabilities {'identical to' if same else 'DIFFERENT from'} {a.same_as}'s")
        ok = ok and same
    sys.exit(0 if ok else 1)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("split")
    s.add_argument("csv")
    s.add_argument("dir")
    s.add_argument("--test-from", choices=["start", "end"], default="end")
    s.add_argument("--test-fraction", type=float, default=0.25)
    s.add_argument("--folds", type=int, default=10)
    s.add_argument("--seed", type=int, default=1)
    s.add_argument("--rows", type=int, default=0)
    s = sub.add_parser("peers")
    s.add_argument("dir")
    s.add_argument("--hidden", type=int, required=True)
    s.add_argument("--seed", type=int, default=1)
    s = sub.add_parser("report")
    s.add_argument("dir")
    s.add_argument("out")
    s = sub.add_parser("check")
    s.add_argument("predictions")
    s.add_argument("--min-accuracy", type=float, required=True)
    s.add_argument("--same-as", help="another run's predictions: exit 1 unless identical")
    a = p.parse_args()
    {"split": cmd_split, "peers": cmd_peers, "report": cmd_report, "check": cmd_check}[a.cmd](a)


if __name__ == "__main__":
    main()
