"""What the two kitchens' worlds share: the rigid-body machinery and the disturbance vocabulary."""
