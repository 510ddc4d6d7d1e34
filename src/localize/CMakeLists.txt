# A query image to a pose: backbone, heads, RANSAC (evaluating a split is jobs's).
focustune_layer(localize DEPENDS backbone common geometry gpu head image map nn pose)
