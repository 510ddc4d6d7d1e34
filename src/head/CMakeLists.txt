# The scene-coordinate head: its layers, initialisation, dehomogenisation and ACE's head files.
focustune_layer(head DEPENDS common io)
