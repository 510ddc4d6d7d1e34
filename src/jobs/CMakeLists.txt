# What a user runs that spans mapping and localization (the map's debug point cloud).
focustune_layer(jobs DEPENDS backbone common debug gpu io localize mapping)
