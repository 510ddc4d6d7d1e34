# A query image to a pose: backbone, heads, RANSAC; evaluation against ground truth.
focustune_layer(localize DEPENDS backbone common debug eval geometry gpu head image io map nn pose)
