# ACE's accuracy metrics.
focustune_layer(eval DEPENDS common geometry)
