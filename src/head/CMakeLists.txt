# The scene-coordinate head: its layers, initialisation and dehomogenisation (ACE's head files: io).
focustune_layer(head DEPENDS common)
