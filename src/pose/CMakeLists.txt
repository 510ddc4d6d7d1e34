# P3P, PnP refinement and RANSAC on the host.
focustune_layer(pose DEPENDS common geometry)
