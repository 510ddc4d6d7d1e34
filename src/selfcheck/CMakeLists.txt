# `focustune selfcheck`: every GPU kernel once on odd shapes against its CPU implementation.
focustune_layer(selfcheck DEPENDS common cpu_reference gpu image nn)
