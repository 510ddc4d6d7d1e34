# Plain records a mapping run shows of itself (a visit's pictures, a training row), so the runtime
# can produce them and the pictures layer draw them without either seeing the other (headers only).
focustune_layer(records DEPENDS image)
