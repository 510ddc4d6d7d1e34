# Mapping frames in memory: buffer fill (focus masks, sampling), head training, the map (reading
# a scene folder and writing --debug-dir are jobs').
focustune_layer(mapping DEPENDS backbone common geometry gpu head image map nn records scene storage train weights PUSH_CONSTANTS)
