# Camera conventions: intrinsics and camera-to-world poses (headers only).
focustune_layer(geometry PUBLIC_LIBRARIES Eigen3::Eigen)
