# One head training iteration on the GPU: forward, loss, backward, AdamW.
focustune_layer(train DEPENDS common gpu head nn PUSH_CONSTANTS)
