# A scene in memory: posed, calibrated frames and sparse SfM models (headers only).
focustune_layer(scene DEPENDS geometry)
