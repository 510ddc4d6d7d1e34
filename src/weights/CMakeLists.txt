# The backbones' weights in memory and the architectures they must match: plain C++, shared by the
# file readers (io), the map's embedded copy (map) and the GPU backbones.
focustune_layer(weights DEPENDS common storage)
