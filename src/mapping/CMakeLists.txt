# Mapping a scene: inputs, buffer fill (focus masks, sampling), head training, the map file.
focustune_layer(mapping DEPENDS backbone common debug geometry gpu head image io map nn train PUSH_CONSTANTS)
