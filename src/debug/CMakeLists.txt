# Pictures for a person (PNG, SVG, PLY) from plain data: no GPU, no mapping or localization.
focustune_layer(debug DEPENDS common eval geometry image io PRIVATE_LIBRARIES opencv_core opencv_imgproc opencv_imgcodecs)
