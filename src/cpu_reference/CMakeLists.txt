# The CPU implementation of every kernel: what the tests and `focustune selfcheck` compare against.
focustune_layer(cpu_reference DEPENDS common head image mapping nn train)
