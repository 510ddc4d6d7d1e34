# The file formats users bring (images, ACE/7-Scenes/Cambridge/12-Scenes datasets, COLMAP and NVM
# models, poses, XFeat's ONNX, ACE's .pt heads and encoder): the tools' side, with the codecs, protobuf
# and libzip; never linked into the runtime library. No GPU.
focustune_layer(io DEPENDS common geometry head image scene storage weights
  PRIVATE_LIBRARIES opencv_core opencv_imgproc opencv_imgcodecs onnx_proto PkgConfig::LIBZIP)
