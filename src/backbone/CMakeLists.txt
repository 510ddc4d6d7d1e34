# The frozen feature extractors (XFeat, ACE's encoder) on the GPU ops.
focustune_layer(backbone DEPENDS common gpu image nn storage weights)
