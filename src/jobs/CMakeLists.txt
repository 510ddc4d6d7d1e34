# What a user runs on files, over the runtime: mapping a scene folder (with --debug-dir),
# evaluating a split, heads and weights from their files, the map's debug point cloud, validation
# folds of a mapping split.
focustune_layer(jobs DEPENDS backbone common debug eval gpu image io localize map mapping pose scene)
