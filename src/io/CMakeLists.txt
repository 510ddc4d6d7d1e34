# Every file format users bring or we write, including image decoding: no GPU.
focustune_layer(io DEPENDS common geometry image
  PRIVATE_LIBRARIES opencv_core opencv_imgproc opencv_imgcodecs onnx_proto PkgConfig::LIBZIP)
