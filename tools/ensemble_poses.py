#!/usr/bin/python3
"""What an ensemble of maps would localize, measured from their pose files without making it:
per query the pose of the member with the most RANSAC inliers (ties: the first), the rule the
localizer applies to a map's heads (src/localize/localizer.cpp). Issue 24's lever "seed ensembles
of narrow heads at query time", on the validation folds of tools/bench_levers.sh runs.

  tools/ensemble_poses.py OUT RUN RUN [RUN...]

OUT is a bench_levers output folder ($FOCUSTUNE_BUILD_DIR/bench_levers-validation), each RUN a
run in it (e.g. fast-epochs30 fast-epochs30-seed2090). For every fold all RUNs have results on, it
prints each member's 5cm/5deg and 10cm/5deg shares, the ensemble's, and the oracle's (the member
closest to the truth: what a perfect choice of member would reach), then their means over those
folds. Only the standard library.
"""
import os
import sys

from redkitchen_results import fold_tags, pose_errors, pose_inliers, share

THRESHOLDS = ((5.0, 5.0), (10.0, 5.0))  # cm, deg


def fold_numbers(out, run):
    """The folds RUN has been mapped and evaluated on (its poses are written with the metrics)."""
    return {int(tag.rsplit("-", 1)[1]) for tag in fold_tags(out, run)}


def ensemble(errors, inliers):
    """{name: errors} of the member with the most inliers per query."""
    chosen = {}
    for name in errors[0]:
        best = max(range(len(errors)), key=lambda k: (inliers[k].get(name, 0), -k))
        if name in errors[best]:
            chosen[name] = errors[best][name]
    return chosen


def oracle(errors):
    """{name: errors} of the member nearest the truth (within 5 deg first, then by translation)."""
    chosen = {}
    for name in errors[0]:
        there = [e[name] for e in errors if name in e]
        chosen[name] = min(there, key=lambda e: (not e[0] < 5.0, e[1]))
    return chosen


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    out, runs = sys.argv[1], sys.argv[2:]
    folds = sorted(set.intersection(*(fold_numbers(out, r) for r in runs)))
    if not folds:
        sys.exit(f"ensemble_poses.py: no fold of {out} has poses of every run ({', '.join(runs)})")
    labels = runs + ["ensemble (most inliers)", "oracle (best member)"]
    rows = {label: [] for label in labels}
    for k in folds:
        paths = [os.path.join(out, f"{r}.fold-{k}.poses.txt") for r in runs]
        errors = [pose_errors(p) for p in paths]
        inliers = [pose_inliers(p) for p in paths]
        names = sorted(errors[0])
        for label, e in zip(labels, errors + [ensemble(errors, inliers), oracle(errors)]):
            rows[label].append([share(e, names, cm, deg) for cm, deg in THRESHOLDS])
    print(f"\nensemble of {len(runs)} maps on folds {', '.join(map(str, folds))} (5cm/5deg / 10cm/5deg %)")
    print("| member | mean | " + " | ".join(f"fold {k}" for k in folds) + " |")
    print("|---|---|" + "---|" * len(folds))
    for label in labels:
        per = rows[label]
        mean = [sum(x[i] for x in per) / len(per) for i in range(2)]
        print(f"| {label} | {mean[0]:.1f} / {mean[1]:.1f} | " + " | ".join(f"{a:.0f} / {b:.0f}" for a, b in per) + " |")


if __name__ == "__main__":
    main()
