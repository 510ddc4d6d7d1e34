# Images in host memory, the augmentation and the warp it plans, gray conversion: no GPU, no codecs.
focustune_layer(image DEPENDS common geometry)
