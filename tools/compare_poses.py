#!/usr/bin/python3
"""Which query frames two relocalization runs fail on, and how far those frames are from the
mapping cameras (issue 6's question: is a miss ours, or one the reference misses too?).

  tools/compare_poses.py SCENE POSES [REFERENCE_POSES]

SCENE is an ACE-layout scene (train/ and test/ with poses/); POSES and REFERENCE_POSES are pose
files as `focustune eval --out` and ACE write them (`name qw qx qy qz tx ty tz r_err_deg t_err_m
inliers`), e.g. ../shared/reference/ace-xfeat-uniform/poses_test.txt. For each threshold it
prints how many frames each run misses, how many misses they share, and for the frames each run
gets and misses the median distance to the nearest mapping camera and the median viewing-angle
gap to the mapping cameras within 25 cm (a measure of how well the mapping frames cover the
query). Only numpy.
"""
import glob
import os
import sys

import numpy as np

from redkitchen_results import pose_errors, segments_of, share

THRESHOLDS = ((10.0, 5.0), (5.0, 5.0), (2.0, 2.0))  # cm, deg
NEAR_M = 0.25


def camera_to_world(split_dir):
    poses = {}
    for path in sorted(glob.glob(os.path.join(split_dir, "poses", "*.pose.txt"))):
        name = os.path.basename(path).replace(".pose.txt", ".color.jpg")
        poses[name] = np.loadtxt(path)
    if not poses:
        sys.exit(f"compare_poses.py: no poses under {split_dir}/poses")
    return poses


def errors(path):
    try:
        return pose_errors(path)
    except ValueError as e:
        sys.exit(f"compare_poses.py: {e}")


def coverage(mapping, query):
    centres = np.array([m[:3, 3] for m in mapping.values()])
    axes = np.array([m[:3, 2] for m in mapping.values()])
    cov = {}
    for name, m in query.items():
        dist = np.linalg.norm(centres - m[:3, 3], axis=1)
        gap = np.degrees(np.arccos(np.clip(axes @ m[:3, 2], -1.0, 1.0)))
        near = dist < NEAR_M
        cov[name] = (dist.min(), gap[near].min() if near.any() else 180.0)
    return cov


def describe(frames, cov):
    if not frames:
        return "0 frames"
    d = np.median([cov[n][0] for n in frames])
    g = np.median([cov[n][1] for n in frames])
    return f"{len(frames)} frames (nearest mapping camera {d:.2f} m, view gap {g:.0f} deg)"


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    scene = sys.argv[1]
    runs = {"run": errors(sys.argv[2])}
    if len(sys.argv) == 4:
        runs["reference"] = errors(sys.argv[3])
    query = camera_to_world(os.path.join(scene, "test"))
    cov = coverage(camera_to_world(os.path.join(scene, "train")), query)
    names = sorted(query)
    for tag, e in runs.items():
        missing = [n for n in names if n not in e]
        if missing:
            sys.exit(f"compare_poses.py: the {tag} poses lack {len(missing)} query frames, e.g. {missing[0]}")
    for cm, deg in THRESHOLDS:
        print(f"within {cm:g} cm / {deg:g} deg:")
        misses = {}
        for tag, e in runs.items():
            misses[tag] = {n for n in names if not (e[n][1] < cm and e[n][0] < deg)}
            hits = [n for n in names if n not in misses[tag]]
            print(f"  {tag}: gets {describe(hits, cov)}; misses {describe(sorted(misses[tag]), cov)}")
        if len(runs) == 2:
            both = misses["run"] & misses["reference"]
            print(f"  missed by both: {len(both)}; only by run: {len(misses['run'] - both)}; "
                  f"only by reference: {len(misses['reference'] - both)}")
    print("per segment, % within 10cm/5deg and 5cm/5deg" + (" (run vs reference)" if len(runs) == 2 else "") + ":")
    for seg in segments_of(names):
        cells = [f"{tag} {share(e, seg, 10, 5):5.1f} / {share(e, seg, 5, 5):5.1f}" for tag, e in runs.items()]
        print(f"  {seg[0]} .. {seg[-1]} ({len(seg)} frames): " + "; ".join(cells))


if __name__ == "__main__":
    main()
