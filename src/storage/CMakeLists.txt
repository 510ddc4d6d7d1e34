# Plain-C++ files and the data they hold: atomic replacement, little-endian writing, text lines,
# .npy, tensors and conv weights in memory. No codec, no protobuf, no zip: the runtime uses it.
focustune_layer(storage DEPENDS common)
