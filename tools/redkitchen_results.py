"""Reads the outputs of tools/redkitchen_common.sh's runs for the benchmark tables
(bench_redkitchen.sh, bench_levers.sh) and tools/compare_poses.py: one run on test/ (TAG.map.json,
TAG.eval.json) or on the validation folds (TAG.fold-K.map.json, TAG.fold-K.eval.json), and ACE's
reference poses per segment. Only the standard library."""
import json
import math
import os
import re
import statistics

# eval --json keys that are shares or medians of one query split: a validation run gives their
# mean over folds (every fold queries the same number of frames, so a share's mean is the share
# over all the folds' queries).
EVAL_MEANS = ("pct_10cm_5deg", "pct_5cm_5deg", "pct_2cm_2deg", "pct_1cm_1deg", "median_rotation_deg",
              "median_translation_cm", "ms_backbone", "ms_head", "ms_ransac")
MAP_MEANS = ("fill_seconds", "train_seconds", "iterations", "map_bytes")


def fold_tags(out, tag):
    """The fold runs of TAG in OUT that have both stats and metrics, in fold order."""
    pattern = re.compile(re.escape(tag) + r"\.fold-(\d+)\.eval\.json$")
    found = sorted((int(m.group(1)), f) for f in os.listdir(out) if (m := pattern.match(f)))
    return [f"{tag}.fold-{k}" for k, _ in found if os.path.exists(os.path.join(out, f"{tag}.fold-{k}.map.json"))]


def load_run(out, tag):
    """(map stats, eval metrics) of TAG: as written for a test/ run; for a validation run the
    means over its folds, `folds` (how many), `segments` (one per fold: its queries are one
    segment) and the worst segment's shares. None when nothing is done yet."""
    m_path, e_path = os.path.join(out, tag + ".map.json"), os.path.join(out, tag + ".eval.json")
    if os.path.exists(m_path) and os.path.exists(e_path):
        return json.load(open(m_path)), json.load(open(e_path))
    tags = fold_tags(out, tag)
    if not tags:
        return None
    maps = [json.load(open(os.path.join(out, t + ".map.json"))) for t in tags]
    evals = [json.load(open(os.path.join(out, t + ".eval.json"))) for t in tags]
    m = {k: sum(float(x.get(k) or 0) for x in maps) / len(maps) for k in MAP_MEANS}
    m["focustune"] = maps[0].get("focustune", "(build not recorded)")
    e = {k: sum(float(x.get(k) or 0) for x in evals) / len(evals) for k in EVAL_MEANS}
    e["folds"] = len(tags)
    e["segments"] = [seg for x in evals for seg in x.get("segments", [])]
    worst = min(e["segments"], key=lambda s: (s["pct_10cm_5deg"], s["pct_5cm_5deg"]), default=None)
    if worst:
        e["worst_segment"] = f"{worst['first']} .. {worst['last']}"
        e["worst_segment_pct_10cm_5deg"] = worst["pct_10cm_5deg"]
        e["worst_segment_pct_5cm_5deg"] = worst["pct_5cm_5deg"]
    return m, e


def frame_number(name):
    digits = re.findall(r"\d+", os.path.basename(name))
    return int(digits[-1]) if digits else None


def segments_of(names):
    """Runs of consecutive frame numbers within a folder, as `focustune eval` cuts segments
    (eval/segments.h): lists of names, in order."""
    out = []
    for n in names:
        prev = out[-1][-1] if out else None
        a, b = (frame_number(prev), frame_number(n)) if prev else (None, None)
        same_folder = prev is not None and os.path.dirname(prev) == os.path.dirname(n)
        if out and same_folder and a is not None and b is not None and b == a + 1:
            out[-1].append(n)
        else:
            out.append([n])
    return out


def pose_rows(path):
    """{name: fields} of a pose file as `eval --out` and ACE write it (name qw qx qy qz tx ty tz
    r_err_deg t_err_m [inliers])."""
    rows = {}
    with open(path) as f:
        for number, line in enumerate(f, 1):
            fields = line.split()
            if not fields:
                continue
            if len(fields) < 10:
                raise ValueError(f"{path}:{number}: expected name, 7 pose values, r_err_deg, t_err_m")
            rows[fields[0]] = fields
    return rows


def pose_errors(path):
    """{name: (rotation deg, translation cm)} from a pose file (pose_rows)."""
    return {n: (float(f[8]), float(f[9]) * 100.0) for n, f in pose_rows(path).items()}


def pose_inliers(path):
    """{name: RANSAC inliers} from a pose file that has them (`eval --out` writes them; 0 if absent)."""
    return {n: int(f[10]) if len(f) > 10 else 0 for n, f in pose_rows(path).items()}


def share(errors, names, cm, deg):
    """Percent of `names` strictly within cm / deg (a missing or non-finite error is a miss)."""
    hits = sum(1 for n in names if n in errors and math.isfinite(errors[n][1]) and errors[n][1] < cm and errors[n][0] < deg)
    return 100.0 * hits / len(names) if names else 0.0


def mean_spread(values, digits=1):
    """A figure for the tables: one run's value, or several runs' (seeds') as mean ± population sd."""
    mean = sum(values) / len(values)
    return f"{mean:.{digits}f}" if len(values) == 1 else f"{mean:.{digits}f} ± {statistics.pstdev(values):.{digits}f}"
