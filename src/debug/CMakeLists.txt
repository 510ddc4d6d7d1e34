# Pictures for a person (PNG, SVG, PLY) from plain data (records, eval): no GPU.
focustune_layer(debug DEPENDS common eval geometry image records storage PRIVATE_LIBRARIES opencv_core opencv_imgproc opencv_imgcodecs)
