# The map file: heads, backbone identity and metadata.
focustune_layer(map DEPENDS common head storage weights)
